// tracks.png of `pdm identify`: drawn here because the runtime libraries do not use cairo.
#include "pdm/report/identify_figure.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "cairo_bytes.h"

namespace pdm::report {
namespace {

struct Rgb {
  double r, g, b;
};

// Dominance colour ramp (blue = submissive, yellow = dominant; after viridis' end points).
Rgb ramp(double d) {
  static const Rgb stops[] = {{0.27, 0.00, 0.33}, {0.13, 0.57, 0.55}, {0.99, 0.91, 0.14}};
  d = std::clamp(d, 0.0, 1.0) * 2.0;
  const int i = std::min(1, static_cast<int>(d));
  const double t = d - i;
  return {stops[i].r + t * (stops[i + 1].r - stops[i].r),
          stops[i].g + t * (stops[i + 1].g - stops[i].g),
          stops[i].b + t * (stops[i + 1].b - stops[i].b)};
}

}  // namespace

std::string identify_tracks_png(const identify::IdentifyResult& result,
                                const identify::TrackSet& tracks) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& r : result.frames) {
    x0 = std::min(x0, r.x_m), x1 = std::max(x1, r.x_m);
    y0 = std::min(y0, r.y_m), y1 = std::max(y1, r.y_m);
  }
  if (result.frames.empty()) x0 = y0 = 0, x1 = y1 = 1;
  const int width = 900, height = 760, margin = 40, bar = 70;
  const double span = std::max({x1 - x0, y1 - y0, 1.0});
  const double scale = std::min((width - 2.0 * margin - bar) / std::max(x1 - x0, 1e-9),
                                (height - 2.0 * margin) / std::max(y1 - y0, 1e-9));
  const double s = std::min(scale, (width - 2.0 * margin - bar) / span * 4.0);
  auto px = [&](double x) { return margin + (x - x0) * s; };
  auto py = [&](double y) { return height - margin - (y - y0) * s; };  // y up
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  // Segments between consecutive frames of the same pedestrian (frames are sorted by frame, id).
  std::map<std::int64_t, const identify::FrameDominance*> previous;
  for (const auto& r : result.frames) {
    auto it = previous.find(r.id);
    if (it != previous.end()) {
      const Rgb c = ramp(r.dominance);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_move_to(cr, px(it->second->x_m), py(it->second->y_m));
      cairo_line_to(cr, px(r.x_m), py(r.y_m));
      cairo_stroke(cr);
    }
    previous[r.id] = &r;
  }
  // Colour bar with labels.
  const double bx = width - bar + 10, by0 = margin, by1 = height - margin;
  for (int i = 0; i < 100; ++i) {
    const Rgb c = ramp(i / 99.0);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    const double ya = by1 - (by1 - by0) * (i + 1) / 100.0;
    cairo_rectangle(cr, bx, ya, 18, (by1 - by0) / 100.0 + 0.5);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  cairo_move_to(cr, bx + 22, by0 + 10);
  cairo_show_text(cr, "d=1");
  cairo_move_to(cr, bx + 22, by1);
  cairo_show_text(cr, "d=0");
  // 1 m and 5 m scale bar.
  const double len = s * 5.0;
  cairo_set_line_width(cr, 1.5);
  cairo_move_to(cr, margin, height - 15);
  cairo_line_to(cr, margin + len, height - 15);
  cairo_stroke(cr);
  cairo_move_to(cr, margin + len + 6, height - 11);
  cairo_show_text(cr, "5 m");
  (void)tracks;
  cairo_destroy(cr);
  std::string png;
  cairo_surface_write_to_png_stream(surface, detail::append_to_string, &png);
  cairo_surface_destroy(surface);
  return png;
}

}  // namespace pdm::report
