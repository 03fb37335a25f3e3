#include "options.h"

#include <optional>

#include "pdm/common/error.h"
#include "pdm/common/text.h"

namespace pdm::cli {

std::pair<int, int> parse_pair(const std::string& text, char separator, const std::string& field,
                               const std::string& expected) {
  const auto at = text.find(separator);
  const auto a = at == std::string::npos ? std::nullopt : parse_int(text.substr(0, at));
  const auto b = at == std::string::npos ? std::nullopt : parse_int(text.substr(at + 1));
  if (!a || !b || *a <= 0 || *b <= 0 || *a > 100000 || *b > 100000)
    throw InputError("", 0, field, "expected " + expected + ", got '" + text + "'");
  return {static_cast<int>(*a), static_cast<int>(*b)};
}

void parse_frame_size(const std::string& text, const std::string& field,
                      renderer::RenderSettings& settings) {
  const auto [width, height] =
      parse_pair(text, 'x', field, "WIDTHxHEIGHT with even sizes, e.g. 960x540");
  if (width % 2 != 0 || height % 2 != 0 || width > 8192 || height > 8192)
    throw InputError("", 0, field, "expected even sizes up to 8192, got '" + text + "'");
  settings.width = width;
  settings.height = height;
}

std::string frame_size_text(const renderer::RenderSettings& settings) {
  return std::to_string(settings.width) + "x" + std::to_string(settings.height);
}

void add_rater_panel_options(CLI::App* cmd, regression::RaterModel& raters) {
  CLI::Option_group* panel = cmd->add_option_group("rater panel", "the simulated raters");
  panel->option_defaults()->always_capture_default();
  panel->add_option("--careless", raters.careless_share,
                    "share of careless participants (random answers, fail the attention check)");
  panel->add_option(
      "--video-sd", raters.video_sd,
      "sd of the per-video effect in dominance units (0 = raters are the only noise)");
  panel->add_option("--leniency-sd", raters.leniency_sd,
                    "sd of per-rater leniency (dominance units)");
  panel->add_option("--concentration", raters.concentration,
                    "Beta concentration of a rater's impression of a video (larger = less noise)");
}

std::string comma_list(const std::vector<std::string>& items) {
  std::string text;
  for (const auto& item : items)
    text += (text.empty() ? "" : ",") + item;
  return text;
}

}  // namespace pdm::cli
