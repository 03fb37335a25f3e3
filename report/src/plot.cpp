#include "pdm/report/plot.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>

#include "cairo_bytes.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"

namespace pdm::report {

Color dominance_color(double d) {
  const double t = std::clamp(d, 0.0, 1.0);
  return {0.15 + 0.7 * t, 0.2, 0.85 - 0.7 * t};
}

Color palette(size_t index) {
  static constexpr Color kColors[] = {
      {0.000, 0.447, 0.698}, {0.835, 0.369, 0.000}, {0.000, 0.620, 0.451}, {0.800, 0.475, 0.655},
      {0.337, 0.706, 0.914}, {0.902, 0.624, 0.000}, {0.941, 0.894, 0.259}, {0.0, 0.0, 0.0}};
  return kColors[index % (sizeof kColors / sizeof kColors[0])];
}

namespace {

struct Range {
  double lo = 0, hi = 1;
};

using detail::nice_step;

Range data_range(const Chart& c, bool x_axis) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& s : c.series) {
    const auto& v = x_axis ? s.x : s.y;
    for (double d : v)
      if (std::isfinite(d)) lo = std::min(lo, d), hi = std::max(hi, d);
    if (!x_axis) {
      for (double d : s.y_low)
        if (std::isfinite(d)) lo = std::min(lo, d);
      for (double d : s.y_high)
        if (std::isfinite(d)) hi = std::max(hi, d);
      if (s.kind == SeriesKind::bars) lo = std::min(lo, 0.0), hi = std::max(hi, 0.0);
    }
  }
  if (x_axis && !c.x_categories.empty()) {
    lo = -0.6;
    hi = static_cast<double>(c.x_categories.size()) - 0.4;
    return {lo, hi};
  }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi - lo < 1e-12) lo -= 0.5, hi += 0.5;
  const double pad = 0.05 * (hi - lo);
  return {lo - pad, hi + pad};
}

std::string tick_text(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  if (std::fabs(v) < step * 1e-6) v = 0;
  return format_fixed(v, decimals);
}

class Painter {
 public:
  Painter(cairo_t* cr, const Chart& chart) : cr_(cr), c_(chart) {
    xr_ = data_range(chart, true);
    yr_ = data_range(chart, false);
    if (chart.x_min) xr_.lo = *chart.x_min;
    if (chart.x_max) xr_.hi = *chart.x_max;
    if (chart.y_min) yr_.lo = *chart.y_min;
    if (chart.y_max) yr_.hi = *chart.y_max;
    rotate_categories_ = chart.x_categories.size() > 10;
    size_t entries = 0;
    for (const auto& s : chart.series)
      entries += s.label.empty() ? 0 : 1;
    left_ = 78;
    right_ = chart.width_px - 20.0;
    // The legend sits in a band above the plot so it never hides data.
    top_ = chart.legend && entries ? 14.0 + 18.0 * static_cast<double>(entries) : 20.0;
    bottom_ = chart.height_px - (rotate_categories_ ? 86.0 : 58.0);
  }

  void draw() {
    cairo_set_source_rgb(cr_, 1, 1, 1);
    cairo_paint(cr_);
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    grid_and_axes();
    cairo_save(cr_);
    cairo_rectangle(cr_, left_, top_, right_ - left_, bottom_ - top_);
    cairo_clip(cr_);
    for (const auto& line : c_.reference_lines)
      reference(line);
    size_t bar_series = 0, bar_count = 0;
    for (const auto& s : c_.series)
      bar_count += s.kind == SeriesKind::bars ? 1 : 0;
    for (size_t i = 0; i < c_.series.size(); ++i) {
      const auto& s = c_.series[i];
      const Color col = s.color.value_or(palette(i));
      if (s.kind == SeriesKind::bars)
        bars(s, col, bar_series++, bar_count);
      else if (s.kind == SeriesKind::line || s.kind == SeriesKind::dashed_line)
        polyline(s, col);
      else
        points(s, col);
    }
    cairo_restore(cr_);
    if (c_.legend) legend();
  }

 private:
  double px(double x) const { return left_ + (x - xr_.lo) / (xr_.hi - xr_.lo) * (right_ - left_); }
  double py(double y) const {
    return bottom_ - (y - yr_.lo) / (yr_.hi - yr_.lo) * (bottom_ - top_);
  }

  void text(const std::string& s, double x, double y, double size, double align_x, double align_y,
            double angle = 0) {
    detail::draw_text(cr_, s, x, y, size, align_x, align_y, angle);
  }

  void grid_and_axes() {
    cairo_set_line_width(cr_, 1);
    const double ystep = nice_step(yr_.hi - yr_.lo, 6);
    for (double y = std::ceil(yr_.lo / ystep) * ystep; y <= yr_.hi + 1e-9 * ystep; y += ystep) {
      cairo_set_source_rgb(cr_, 0.9, 0.9, 0.9);
      cairo_move_to(cr_, left_, std::round(py(y)) + 0.5);
      cairo_line_to(cr_, right_, std::round(py(y)) + 0.5);
      cairo_stroke(cr_);
      cairo_set_source_rgb(cr_, 0.2, 0.2, 0.2);
      text(tick_text(y, ystep), left_ - 6, py(y), 12, 1.0, 0.5);
    }
    cairo_set_source_rgb(cr_, 0.2, 0.2, 0.2);
    if (!c_.x_categories.empty()) {
      for (size_t i = 0; i < c_.x_categories.size(); ++i) {
        if (rotate_categories_)
          text(c_.x_categories[i], px(static_cast<double>(i)), bottom_ + 6, 10, 1.0, 0.5,
               -3.14159265358979323846 / 2);
        else
          text(c_.x_categories[i], px(static_cast<double>(i)), bottom_ + 6, 12, 0.5, 0.0);
      }
    } else {
      const double xstep = nice_step(xr_.hi - xr_.lo, 8);
      for (double x = std::ceil(xr_.lo / xstep) * xstep; x <= xr_.hi + 1e-9 * xstep; x += xstep) {
        cairo_set_source_rgb(cr_, 0.9, 0.9, 0.9);
        cairo_move_to(cr_, std::round(px(x)) + 0.5, top_);
        cairo_line_to(cr_, std::round(px(x)) + 0.5, bottom_);
        cairo_stroke(cr_);
        cairo_set_source_rgb(cr_, 0.2, 0.2, 0.2);
        text(tick_text(x, xstep), px(x), bottom_ + 6, 12, 0.5, 0.0);
      }
    }
    cairo_set_source_rgb(cr_, 0.2, 0.2, 0.2);
    cairo_rectangle(cr_, left_ + 0.5, top_ + 0.5, right_ - left_, bottom_ - top_);
    cairo_stroke(cr_);
    text(c_.x_label, 0.5 * (left_ + right_), c_.height_px - 8.0, 14, 0.5, 1.0);
    text(c_.y_label, 16, 0.5 * (top_ + bottom_), 14, 0.5, 0.0, -3.14159265358979323846 / 2);
  }

  void reference(const ReferenceLine& l) {
    cairo_set_source_rgb(cr_, 0.35, 0.35, 0.35);
    cairo_set_line_width(cr_, 1.2);
    const double dash[] = {6, 4};
    cairo_set_dash(cr_, dash, 2, 0);
    cairo_move_to(cr_, px(xr_.lo), py(l.slope * xr_.lo + l.offset));
    cairo_line_to(cr_, px(xr_.hi), py(l.slope * xr_.hi + l.offset));
    cairo_stroke(cr_);
    cairo_set_dash(cr_, nullptr, 0, 0);
  }

  void error_bar(const Series& s, size_t i, double x) {
    if (s.y_low.size() != s.y.size() || s.y_high.size() != s.y.size()) return;
    cairo_set_source_rgb(cr_, 0.1, 0.1, 0.1);
    cairo_set_line_width(cr_, 1.2);
    cairo_move_to(cr_, x, py(s.y_low[i]));
    cairo_line_to(cr_, x, py(s.y_high[i]));
    for (double y : {s.y_low[i], s.y_high[i]}) {
      cairo_move_to(cr_, x - 4, py(y));
      cairo_line_to(cr_, x + 4, py(y));
    }
    cairo_stroke(cr_);
  }

  void bars(const Series& s, Color col, size_t index, size_t count) {
    const double slot = (px(1) - px(0)) * 0.8;
    const double width = slot / static_cast<double>(count);
    for (size_t i = 0; i < s.y.size(); ++i) {
      const double x0 = px(s.x[i]) - 0.5 * slot + width * static_cast<double>(index);
      const double y0 = py(0), y1 = py(s.y[i]);
      cairo_set_source_rgb(cr_, col.r, col.g, col.b);
      cairo_rectangle(cr_, x0, std::min(y0, y1), width * 0.92, std::fabs(y1 - y0));
      cairo_fill(cr_);
      error_bar(s, i, x0 + 0.46 * width);
    }
  }

  void polyline(const Series& s, Color col) {
    cairo_set_source_rgb(cr_, col.r, col.g, col.b);
    cairo_set_line_width(cr_, 2);
    set_dash(s.kind == SeriesKind::dashed_line);
    for (size_t i = 0; i < s.y.size(); ++i)
      (i ? cairo_line_to : cairo_move_to)(cr_, px(s.x[i]), py(s.y[i]));
    cairo_stroke(cr_);
    set_dash(false);
  }

  void set_dash(bool dashed) {
    static constexpr double kDash[] = {7.0, 5.0};
    cairo_set_dash(cr_, kDash, dashed ? 2 : 0, 0.0);
  }

  void points(const Series& s, Color col) {
    for (size_t i = 0; i < s.y.size(); ++i) {
      error_bar(s, i, px(s.x[i]));
      cairo_set_source_rgb(cr_, col.r, col.g, col.b);
      cairo_arc(cr_, px(s.x[i]), py(s.y[i]), 4, 0, 2 * 3.14159265358979323846);
      cairo_fill(cr_);
    }
  }

  void legend() {
    double y = 12;
    cairo_set_font_size(cr_, 12);
    double widest = 0;
    for (const auto& s : c_.series) {
      cairo_text_extents_t e;
      cairo_text_extents(cr_, s.label.c_str(), &e);
      widest = std::max(widest, e.x_advance);
    }
    const double x = right_ - widest - 40;
    for (size_t i = 0; i < c_.series.size(); ++i) {
      const auto& s = c_.series[i];
      if (s.label.empty()) continue;
      const Color col = s.color.value_or(palette(i));
      cairo_set_source_rgb(cr_, col.r, col.g, col.b);
      if (s.kind == SeriesKind::dashed_line) {
        legend_dashes(x, y);
      } else {
        if (s.kind == SeriesKind::points)
          cairo_arc(cr_, x + 8, y, 4, 0, 2 * 3.14159265358979323846);
        else
          cairo_rectangle(cr_, x, y - 5, 16, 10);
        cairo_fill(cr_);
      }
      cairo_set_source_rgb(cr_, 0.1, 0.1, 0.1);
      text(s.label, x + 22, y, 12, 0.0, 0.5);
      y += 18;
    }
  }

  /// A dashed line's legend sample: two dashes the height of the other samples' boxes.
  void legend_dashes(double x, double y) {
    cairo_rectangle(cr_, x, y - 5, 7, 10);
    cairo_rectangle(cr_, x + 10, y - 5, 6, 10);
    cairo_fill(cr_);
  }

  cairo_t* cr_;
  const Chart& c_;
  Range xr_, yr_;
  double left_, right_, top_, bottom_;
  bool rotate_categories_ = false;
};

void validate(const Chart& c) {
  if (c.width_px < 200 || c.height_px < 150 || c.width_px > 8000 || c.height_px > 8000)
    throw InputError("chart: size must be 200..8000 x 150..8000 px");
  for (const auto& s : c.series) {
    if (s.x.size() != s.y.size())
      throw InputError("chart: series '" + s.label + "' has different x and y lengths");
    if (!s.y_low.empty() && (s.y_low.size() != s.y.size() || s.y_high.size() != s.y.size()))
      throw InputError("chart: series '" + s.label + "' error bars do not match its points");
  }
}

}  // namespace

std::string render_png(const Chart& chart) {
  validate(chart);
  cairo_surface_t* surface =
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, chart.width_px, chart.height_px);
  cairo_t* cr = cairo_create(surface);
  Painter(cr, chart).draw();
  cairo_destroy(cr);
  std::string png = detail::png_bytes(surface);
  cairo_surface_destroy(surface);
  return png;
}

std::string render_svg(const Chart& chart) {
  validate(chart);
  std::string svg;
  cairo_surface_t* surface = cairo_svg_surface_create_for_stream(detail::append_to_string, &svg,
                                                                 chart.width_px, chart.height_px);
  cairo_t* cr = cairo_create(surface);
  Painter(cr, chart).draw();
  cairo_destroy(cr);
  return detail::finished_svg(surface, svg);
}

void write_png(const Chart& chart, const std::filesystem::path& path) {
  write_file_atomic(path, render_png(chart));
}
void write_svg(const Chart& chart, const std::filesystem::path& path) {
  write_file_atomic(path, render_svg(chart));
}

}  // namespace pdm::report
