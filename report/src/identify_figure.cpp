// tracks.png of `pdm identify`: drawn here because the runtime libraries do not use cairo.
#include "pdm/report/identify_figure.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "cairo_bytes.h"
#include "pdm/report/plot.h"

namespace pdm::report {
namespace {

constexpr int kWidth = 900, kHeight = 760, kMargin = 40, kBar = 70;

/// World metres to pixels: equal scale on both axes, y up.
struct TopView {
  double x0 = 0, y0 = 0, s = 1;
  double px(double x) const { return kMargin + (x - x0) * s; }
  double py(double y) const { return kHeight - kMargin - (y - y0) * s; }
};

TopView fit_view(const identify::IdentifyResult& result) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& r : result.frames) {
    x0 = std::min(x0, r.x_m), x1 = std::max(x1, r.x_m);
    y0 = std::min(y0, r.y_m), y1 = std::max(y1, r.y_m);
  }
  if (result.frames.empty()) x0 = y0 = 0, x1 = y1 = 1;
  const double span = std::max({x1 - x0, y1 - y0, 1.0});
  const double scale = std::min((kWidth - 2.0 * kMargin - kBar) / std::max(x1 - x0, 1e-9),
                                (kHeight - 2.0 * kMargin) / std::max(y1 - y0, 1e-9));
  return {x0, y0, std::min(scale, (kWidth - 2.0 * kMargin - kBar) / span * 4.0)};
}

/// Segments between consecutive frames of the same pedestrian (frames are sorted by frame, id).
void draw_tracks(cairo_t* cr, const TopView& view, const identify::IdentifyResult& result) {
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  std::map<std::int64_t, const identify::FrameDominance*> previous;
  for (const auto& r : result.frames) {
    auto it = previous.find(r.id);
    if (it != previous.end()) {
      const Color c = dominance_color(r.dominance);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_move_to(cr, view.px(it->second->x_m), view.py(it->second->y_m));
      cairo_line_to(cr, view.px(r.x_m), view.py(r.y_m));
      cairo_stroke(cr);
    }
    previous[r.id] = &r;
  }
}

void draw_colour_bar(cairo_t* cr) {
  const double bx = kWidth - kBar + 10, by0 = kMargin, by1 = kHeight - kMargin;
  for (int i = 0; i < 100; ++i) {
    const Color c = dominance_color(i / 99.0);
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
}

void draw_scale_bar(cairo_t* cr, const TopView& view) {
  const double len = view.s * 5.0;
  cairo_set_line_width(cr, 1.5);
  cairo_move_to(cr, kMargin, kHeight - 15);
  cairo_line_to(cr, kMargin + len, kHeight - 15);
  cairo_stroke(cr);
  cairo_move_to(cr, kMargin + len + 6, kHeight - 11);
  cairo_show_text(cr, "5 m");
}

}  // namespace

std::string identify_tracks_png(const identify::IdentifyResult& result,
                                const identify::TrackSet& /*tracks*/) {
  const TopView view = fit_view(result);
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, kWidth, kHeight);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  draw_tracks(cr, view, result);
  draw_colour_bar(cr);
  draw_scale_bar(cr, view);
  cairo_destroy(cr);
  std::string png = detail::png_bytes(surface);
  cairo_surface_destroy(surface);
  return png;
}

}  // namespace pdm::report
