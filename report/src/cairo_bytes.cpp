#include "cairo_bytes.h"

#include <cstddef>
#include <map>
#include <regex>

namespace pdm::report::detail {

cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

std::string normalise_svg_ids(const std::string& svg) {
  static const std::regex id(R"((surface|glyph|clip|image|pattern|mask|source)(\d+)(-\d+)?)");
  std::map<std::string, std::string> renamed;
  std::map<std::string, int> next;
  std::string out;
  std::size_t last = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), id); it != std::sregex_iterator();
       ++it) {
    const auto& m = *it;
    out.append(svg, last, static_cast<std::size_t>(m.position()) - last);
    const std::string kind = m[1].str(), key = kind + m[2].str();
    auto [pos, fresh] = renamed.emplace(key, "");
    if (fresh) pos->second = kind + std::to_string(next[kind]++);
    out += pos->second + m[3].str();
    last = static_cast<std::size_t>(m.position() + m.length());
  }
  out.append(svg, last, std::string::npos);
  return out;
}

}  // namespace pdm::report::detail
