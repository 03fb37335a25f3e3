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

std::string comma_list(const std::vector<std::string>& items) {
  std::string text;
  for (const auto& item : items)
    text += (text.empty() ? "" : ",") + item;
  return text;
}

}  // namespace pdm::cli
