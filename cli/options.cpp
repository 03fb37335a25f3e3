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

void RenderFlags::apply_to(renderer::RenderSettings& settings) const {
  parse_frame_size(size, "--size", settings);
  settings.msaa_samples = no_aa ? 1 : renderer::RenderSettings{}.msaa_samples;
  settings.character = character;
  settings.crf = crf;
  settings.preset = preset;
}

void add_render_options(CLI::App* cmd, RenderFlags& flags) {
  cmd->add_option("--size", flags.size, "size of each half, WIDTHxHEIGHT (even numbers)")
      ->capture_default_str();
  cmd->add_option("--character", flags.character,
                  "character model (glTF/GLB/FBX); default: the project's own");
  cmd->add_flag("--no-aa", flags.no_aa, "turn off 4x multisample anti-aliasing");
  cmd->add_option("--crf", flags.crf, "x264 constant rate factor")
      ->capture_default_str()
      ->check(CLI::Range(0, 51));
  cmd->add_option("--preset", flags.preset, "x264 preset")->capture_default_str();
}

void add_set_argument(CLI::App* cmd, std::string& set) {
  cmd->add_option("set", set, "set folder holding manifest.json")->required();
}

void add_plan_option(CLI::App* cmd, std::string& plan) {
  cmd->add_option("--plan", plan, "plan.csv (pdm study plan)")->required();
}

void add_database_option(CLI::App* cmd, std::string& db) {
  cmd->add_option("--db", db, "study database")->capture_default_str();
}

void add_scenario_dir_option(CLI::App* cmd, std::string& dir) {
  cmd->add_option("--scenario-dir", dir,
                  "read <scenario>.toml from here instead of the built-in study scenarios");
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
