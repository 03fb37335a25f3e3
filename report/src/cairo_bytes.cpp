#include "cairo_bytes.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <regex>

#include "pdm/common/error.h"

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

std::string png_bytes(cairo_surface_t* surface) {
  std::string png;
  const auto status = cairo_surface_write_to_png_stream(surface, append_to_string, &png);
  if (status != CAIRO_STATUS_SUCCESS)
    throw RuntimeError(std::string("cairo PNG: ") + cairo_status_to_string(status));
  return png;
}

std::string finished_svg(cairo_surface_t* surface, const std::string& written) {
  cairo_surface_finish(surface);
  const auto status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS)
    throw RuntimeError(std::string("cairo SVG: ") + cairo_status_to_string(status));
  return normalise_svg_ids(written);
}

double nice_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * mag) return m * mag;
  return 10 * mag;
}

void draw_text(cairo_t* cr, const std::string& s, double x, double y, double size, double align_x,
               double align_y, double angle) {
  cairo_save(cr);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, x, y);
  cairo_rotate(cr, angle);
  cairo_rel_move_to(cr, -e.x_bearing - align_x * e.width, -e.y_bearing - align_y * e.height);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}

}  // namespace pdm::report::detail
