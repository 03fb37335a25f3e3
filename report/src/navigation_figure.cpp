#include "pdm/report/navigation_figure.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include "cairo_bytes.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/report/plot.h"

namespace pdm::report {
namespace {

using navigation::CrowdSummary;
using navigation::VehicleReport;

constexpr double kPi = std::numbers::pi;

void set(cairo_t* cr, Color c, double alpha = 1.0) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

using detail::draw_text;

/// Splits `s` into lines no wider than `width_px` at `size`.
std::vector<std::string> wrap(cairo_t* cr, const std::string& s, double size, double width_px) {
  cairo_save(cr);
  cairo_set_font_size(cr, size);
  std::vector<std::string> lines;
  std::string line;
  std::size_t pos = 0;
  while (pos < s.size()) {
    std::size_t next = s.find(' ', pos);
    if (next == std::string::npos) next = s.size();
    const std::string word = s.substr(pos, next - pos);
    const std::string candidate = line.empty() ? word : line + " " + word;
    cairo_text_extents_t e;
    cairo_text_extents(cr, candidate.c_str(), &e);
    if (e.x_advance > width_px && !line.empty()) {
      lines.push_back(line);
      line = word;
    } else {
      line = candidate;
    }
    pos = next + 1;
  }
  if (!line.empty()) lines.push_back(line);
  cairo_restore(cr);
  return lines;
}

using detail::nice_step;

struct Bounds {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  void add(double x, double y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  void pad(double m) { x0 -= m, y0 -= m, x1 += m, y1 += m; }
};

/// A panel in metres with equal scale on both axes (y up), ticks and grid.
class Panel {
 public:
  Panel(cairo_t* cr, Bounds b, double left_px, double top_px, double scale_px_per_m)
      : cr_(cr), b_(b), left_(left_px), top_(top_px), scale_(scale_px_per_m) {}

  double px(double x) const { return left_ + (x - b_.x0) * scale_; }
  double py(double y) const { return top_ + (b_.y1 - y) * scale_; }
  double width_px() const { return (b_.x1 - b_.x0) * scale_; }
  double height_px() const { return (b_.y1 - b_.y0) * scale_; }
  double bottom_px() const { return top_ + height_px(); }

  void frame(const std::string& x_label, const std::string& y_label, bool x_ticks = true) {
    cairo_set_line_width(cr_, 1);
    // One step for both axes (equal scale); at least three ticks on the shorter one.
    const double span_min = std::min(b_.x1 - b_.x0, b_.y1 - b_.y0);
    const double step =
        std::max(nice_step(span_min, 3), nice_step(b_.x1 - b_.x0 + b_.y1 - b_.y0, 16));
    const auto label = [&](double v) {
      return format_fixed(std::abs(v) < 1e-9 ? 0.0 : v, step < 1 ? 1 : 0);
    };
    for (double x = std::ceil(b_.x0 / step) * step; x <= b_.x1 + 1e-9; x += step) {
      set(cr_, {0.9, 0.9, 0.9});
      cairo_move_to(cr_, std::round(px(x)) + 0.5, top_);
      cairo_line_to(cr_, std::round(px(x)) + 0.5, bottom_px());
      cairo_stroke(cr_);
      set(cr_, {0.2, 0.2, 0.2});
      if (x_ticks) draw_text(cr_, label(x), px(x), bottom_px() + 5, 11, 0.5, 0.0);
    }
    for (double y = std::ceil(b_.y0 / step) * step; y <= b_.y1 + 1e-9; y += step) {
      set(cr_, {0.9, 0.9, 0.9});
      cairo_move_to(cr_, left_, std::round(py(y)) + 0.5);
      cairo_line_to(cr_, left_ + width_px(), std::round(py(y)) + 0.5);
      cairo_stroke(cr_);
      set(cr_, {0.2, 0.2, 0.2});
      draw_text(cr_, label(y), left_ - 5, py(y), 11, 1.0, 0.5);
    }
    set(cr_, {0.2, 0.2, 0.2});
    cairo_rectangle(cr_, left_ + 0.5, top_ + 0.5, width_px(), height_px());
    cairo_stroke(cr_);
    if (!x_label.empty())
      draw_text(cr_, x_label, left_ + 0.5 * width_px(), bottom_px() + 22, 13, 0.5, 0);
    draw_text(cr_, y_label, left_ - 40, top_ + 0.5 * height_px(), 13, 0.5, 0.0, -kPi / 2);
  }

  void clip() {
    cairo_save(cr_);
    cairo_rectangle(cr_, left_, top_, width_px(), height_px());
    cairo_clip(cr_);
  }
  void unclip() { cairo_restore(cr_); }

  void polygon(const std::vector<std::array<double, 2>>& v, Color fill) {
    if (v.empty()) return;
    for (std::size_t i = 0; i < v.size(); ++i)
      (i ? cairo_line_to : cairo_move_to)(cr_, px(v[i][0]), py(v[i][1]));
    if (v.size() > 2) cairo_close_path(cr_);
    set(cr_, fill);
    cairo_set_line_width(cr_, 3);
    if (v.size() > 2) cairo_fill_preserve(cr_);
    cairo_stroke(cr_);
  }

 private:
  cairo_t* cr_;
  Bounds b_;
  double left_, top_, scale_;
};

/// Vertical colour bar for dominance 0..1 at (x, top) with the given height.
void colour_bar(cairo_t* cr, double x, double top, double height) {
  const int steps = 100;
  for (int i = 0; i < steps; ++i) {
    const double d0 = static_cast<double>(i) / steps;
    set(cr, dominance_color(d0 + 0.5 / steps));
    cairo_rectangle(cr, x, top + height * (1.0 - d0 - 1.0 / steps), 16, height / steps + 0.5);
    cairo_fill(cr);
  }
  set(cr, {0.2, 0.2, 0.2});
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, x + 0.5, top + 0.5, 16, height);
  cairo_stroke(cr);
  for (int i = 0; i <= 4; ++i) {
    const double d = 0.25 * i;
    const double y = top + height * (1.0 - d);
    cairo_move_to(cr, x + 16, y);
    cairo_line_to(cr, x + 20, y);
    cairo_stroke(cr);
    draw_text(cr, format_fixed(d, 2), x + 23, y, 11, 0.0, 0.5);
  }
  draw_text(cr, "dominance d (0 submissive, 1 dominant)", x + 56, top + 0.5 * height, 13, 0.5, 0.0,
            -kPi / 2);
}

void draw_caption(cairo_t* cr, const std::vector<std::string>& lines, double x, double y) {
  set(cr, {0.1, 0.1, 0.1});
  for (std::size_t i = 0; i < lines.size(); ++i)
    draw_text(cr, lines[i], x, y + 16.0 * static_cast<double>(i), 12, 0.0, 0.0);
}

/// Runs `paint(cr)` on a surface of the given format and returns the bytes.
std::string render(ImageFormat format, int width_px, int height_px,
                   const std::function<void(cairo_t*)>& paint) {
  std::string bytes;
  cairo_surface_t* surface =
      format == ImageFormat::png
          ? cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width_px, height_px)
          : cairo_svg_surface_create_for_stream(detail::append_to_string, &bytes, width_px,
                                                height_px);
  cairo_t* cr = cairo_create(surface);
  set(cr, {1, 1, 1});
  cairo_paint(cr);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  paint(cr);
  cairo_destroy(cr);
  if (format == ImageFormat::png) {
    bytes = detail::png_bytes(surface);
    cairo_surface_destroy(surface);
    return bytes;
  }
  return detail::finished_svg(surface, bytes);
}

// ---------------------------------------------------------------------------------- crowd figure

/// The robot's dominance at time t: the last complementarity sample at or before t.
double robot_dominance_at(const navigation::CrowdRun& run, int robot, double t, double fallback) {
  double d = fallback;
  for (const auto& s : run.samples)
    if (s.robot == robot && s.time_s <= t + 1e-9) d = s.d_robot;
  return d;
}

constexpr int kCrowdWidthPx = 1000;
constexpr double kCrowdLeftPx = 70, kCrowdRightPx = 140, kCrowdTopPx = 16;

/// The caption's lines as drawn under a figure, measured on a scratch surface (to size the image).
std::vector<std::string> caption_lines(const std::string& caption) {
  cairo_surface_t* scratch = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 10, 10);
  cairo_t* scr = cairo_create(scratch);
  cairo_select_font_face(scr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  auto lines = wrap(scr, caption, 12, kCrowdWidthPx - 40);
  cairo_destroy(scr);
  cairo_surface_destroy(scratch);
  return lines;
}

void trace_path(cairo_t* cr, const Panel& panel, const navigation::CrowdRun& run, std::size_t i) {
  for (std::size_t f = 0; f < run.frames.size(); ++f)
    (f ? cairo_line_to : cairo_move_to)(cr, panel.px(run.frames[f][i][0]),
                                        panel.py(run.frames[f][i][1]));
}

/// A robot's path: a black casing, then segment by segment in the robot's dominance at that time.
void draw_robot_path(cairo_t* cr, const Panel& panel, const navigation::CrowdRun& run,
                     std::size_t i, double d) {
  trace_path(cr, panel, run, i);
  set(cr, {0, 0, 0});
  cairo_set_line_width(cr, 7);
  cairo_stroke(cr);
  int robot_index = 0;
  for (std::size_t k = 0; k < i; ++k)
    robot_index += run.is_robot[k] ? 1 : 0;
  cairo_set_line_width(cr, 4.5);
  for (std::size_t f = 1; f < run.frames.size(); ++f) {
    const double t = run.frame_times_s[f];
    set(cr, dominance_color(robot_dominance_at(run, robot_index, t, d)));
    cairo_move_to(cr, panel.px(run.frames[f - 1][i][0]), panel.py(run.frames[f - 1][i][1]));
    cairo_line_to(cr, panel.px(run.frames[f][i][0]), panel.py(run.frames[f][i][1]));
    cairo_stroke(cr);
  }
}

/// Agent i's path (coloured by its true dominance) with an open circle at the start and a filled
/// one at the end.
void draw_agent(cairo_t* cr, const Panel& panel, const navigation::CrowdRun& run, std::size_t i,
                bool robot) {
  const double d = i < run.agent_dominance.size() ? run.agent_dominance[i] : 0.5;
  const auto& first = run.frames.front()[i];
  const auto& last = run.frames.back()[i];
  if (!robot) {
    trace_path(cr, panel, run, i);
    set(cr, dominance_color(d), 0.85);
    cairo_set_line_width(cr, 2);
    cairo_stroke(cr);
  } else {
    draw_robot_path(cr, panel, run, i, d);
  }
  const double r = robot ? 7 : 4.5;
  set(cr, dominance_color(d));
  cairo_set_line_width(cr, 1.5);
  cairo_new_sub_path(cr);
  cairo_arc(cr, panel.px(first[0]), panel.py(first[1]), r, 0, 2 * kPi);
  cairo_stroke(cr);
  cairo_new_sub_path(cr);
  cairo_arc(cr, panel.px(last[0]), panel.py(last[1]), r, 0, 2 * kPi);
  cairo_fill_preserve(cr);
  set(cr, {0, 0, 0});
  cairo_set_line_width(cr, 1);
  cairo_stroke(cr);
}

}  // namespace

std::string crowd_figure_caption(const CrowdSummary& summary) {
  if (summary.runs_detail.empty()) return "";
  const auto& run = summary.runs_detail.front();
  int pedestrians = 0, robots = 0;
  for (bool r : run.is_robot)
    (r ? robots : pedestrians) += 1;
  std::string caption = summary.scenario + ", seed " + std::to_string(run.seed) + ": paths of " +
                        std::to_string(pedestrians) +
                        " pedestrians (thin, coloured by their true PDM dominance) and " +
                        std::to_string(robots) + (robots == 1 ? " robot" : " robots") +
                        " (thick, outlined, coloured by the robot's own dominance at each moment, "
                        "re-planned every update). Rings: starts; dots: end positions.";
  // The last sample of robot 0 gives the final targets.
  for (auto it = run.samples.rbegin(); it != run.samples.rend(); ++it)
    if (it->robot == 0) {
      caption += " Robot 1 at t = " + format_fixed(it->time_s, 1) + " s: d_robot " +
                 format_fixed(it->d_robot, 2) + ", d_des from estimates " +
                 (std::isnan(it->d_des_estimated) ? std::string("(none yet)")
                                                  : format_fixed(it->d_des_estimated, 2)) +
                 ", from true dominance " + format_fixed(it->d_des_true, 2) + ".";
      break;
    }
  return caption;
}

std::string render_crowd_figure(const CrowdSummary& summary, ImageFormat format) {
  if (summary.runs_detail.empty() || summary.runs_detail.front().frames.empty())
    throw InputError("", 0, "crowd figure", "expected a run with recorded frames");
  const auto& run = summary.runs_detail.front();
  Bounds b;
  for (const auto& f : run.frames)
    for (const auto& p : f)
      b.add(p[0], p[1]);
  for (const auto& o : summary.obstacles)
    for (const auto& p : o)
      b.add(p[0], p[1]);
  b.pad(0.6);
  const double plot_w = kCrowdWidthPx - kCrowdLeftPx - kCrowdRightPx;
  const double scale = std::min(plot_w / (b.x1 - b.x0), 640.0 / (b.y1 - b.y0));
  // Centre horizontally when the height limits the scale.
  const double used_w = (b.x1 - b.x0) * scale;
  const double left = kCrowdLeftPx + 0.5 * (plot_w - used_w);
  const double plot_h = (b.y1 - b.y0) * scale;
  const std::string caption = crowd_figure_caption(summary);
  const auto lines = caption_lines(caption);
  const int height = static_cast<int>(kCrowdTopPx + plot_h + 50 + 16.0 * lines.size() + 10);

  return render(format, kCrowdWidthPx, height, [&](cairo_t* cr) {
    Panel panel(cr, b, left, kCrowdTopPx, scale);
    panel.frame("x (m)", "y (m)");
    panel.clip();
    for (const auto& o : summary.obstacles)
      panel.polygon(o, {0.35, 0.35, 0.35});
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    const std::size_t n = run.frames.front().size();
    // Pedestrians first, robots on top.
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t i = 0; i < n; ++i) {
        const bool robot = i < run.is_robot.size() && run.is_robot[i];
        if (robot == (pass == 1)) draw_agent(cr, panel, run, i, robot);
      }
    panel.unclip();
    set(cr, {0, 0, 0});
    for (std::size_t i = 0; i < n; ++i)
      if (i < run.is_robot.size() && run.is_robot[i]) {
        const auto& last = run.frames.back()[i];
        const double x = std::min(panel.px(last[0]) + 6, left + used_w - 40);
        draw_text(cr, "robot", x, panel.py(last[1]) - 9, 12, 0.0, 1.0);
      }
    colour_bar(cr, left + used_w + 18, kCrowdTopPx, plot_h);
    draw_caption(cr, lines, 20, kCrowdTopPx + plot_h + 46);
  });
}

void write_crowd_figure(const CrowdSummary& summary, const std::filesystem::path& stem) {
  write_file_atomic(stem.string() + ".png", render_crowd_figure(summary, ImageFormat::png));
  write_file_atomic(stem.string() + ".svg", render_crowd_figure(summary, ImageFormat::svg));
}

// ------------------------------------------------------------------------------- crossing figure

namespace {

std::string case_line(const navigation::CrossingResult& r) {
  std::string s =
      r.name + " (d = " + format_fixed(r.dominance, 2) + "): " + navigation::to_string(r.decision);
  if (r.standstill_time_s > 0)
    s += ", stood " + format_fixed(r.standstill_time_s, 1) + " s " + format_fixed(r.stop_gap_m, 1) +
         " m before the crossing";
  else
    s += ", lowest speed " + format_fixed(r.min_speed_before_crossing_mps, 2) + " m/s";
  s += "; min clearance " + format_fixed(r.min_clearance_m, 2) + " m";
  if (r.vehicle_clear_time_s >= 0)
    s += "; vehicle past the crossing at " + format_fixed(r.vehicle_clear_time_s, 1) + " s";
  return s;
}

/// Road, centre line, stop line and zebra crossing of one panel.
void draw_road(cairo_t* cr, const Panel& panel, const Bounds& b, const VehicleReport& report,
               double scale) {
  const auto& sc = report.scenario;
  set(cr, {0.85, 0.85, 0.85});
  cairo_rectangle(cr, panel.px(b.x0), panel.py(sc.road.half_width_m), panel.width_px(),
                  2 * sc.road.half_width_m * scale);
  cairo_fill(cr);
  const double dash[] = {8, 6};
  set(cr, {1, 1, 1});
  cairo_set_line_width(cr, 2);
  cairo_set_dash(cr, dash, 2, 0);
  cairo_move_to(cr, panel.px(b.x0), panel.py(sc.road.lane_center_y_m + sc.road.lane_half_width_m));
  cairo_line_to(cr, panel.px(b.x1), panel.py(sc.road.lane_center_y_m + sc.road.lane_half_width_m));
  cairo_stroke(cr);
  const double stop_x = sc.road.crossing_x_m - report.planner.stop_line_offset_m;
  set(cr, {0.2, 0.2, 0.2});
  cairo_move_to(cr, panel.px(stop_x), panel.py(-sc.road.half_width_m));
  cairo_line_to(cr, panel.px(stop_x), panel.py(sc.road.half_width_m));
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  set(cr, {1, 1, 1});
  for (double y = -sc.road.half_width_m + 0.25; y < sc.road.half_width_m; y += 1.0) {
    cairo_rectangle(cr, panel.px(sc.road.crossing_x_m - 1.0), panel.py(y + 0.5), 2.0 * scale,
                    0.5 * scale);
    cairo_fill(cr);
  }
}

/// The vehicle's path and its footprint once per second, with the time above it.
void draw_vehicle(cairo_t* cr, const Panel& panel, const navigation::CrossingResult& r,
                  const VehicleReport& report, double scale) {
  const auto& sc = report.scenario;
  const Color orange{0.95, 0.6, 0.1};
  set(cr, orange);
  cairo_set_line_width(cr, 2);
  for (std::size_t k = 0; k < r.trace.size(); ++k)
    (k ? cairo_line_to : cairo_move_to)(cr, panel.px(r.trace[k].vehicle_x_m),
                                        panel.py(r.trace[k].vehicle_y_m));
  cairo_stroke(cr);
  double next_t = 0.0;
  for (const auto& s : r.trace) {
    if (s.time_s + 1e-9 < next_t) continue;
    next_t += 1.0;
    cairo_save(cr);
    cairo_translate(cr, panel.px(s.vehicle_x_m), panel.py(s.vehicle_y_m));
    cairo_rotate(cr, -s.heading_rad);
    cairo_rectangle(cr, -0.5 * sc.vehicle.length_m * scale, -0.5 * sc.vehicle.width_m * scale,
                    sc.vehicle.length_m * scale, sc.vehicle.width_m * scale);
    cairo_restore(cr);
    set(cr, orange, 0.35);
    cairo_fill_preserve(cr);
    set(cr, {0.5, 0.3, 0.0});
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    draw_text(cr, format_fixed(s.time_s, 0), panel.px(s.vehicle_x_m),
              panel.py(s.vehicle_y_m + 0.5 * sc.vehicle.width_m) - 2, 9, 0.5, 1.0);
  }
}

/// The pedestrian on the crossing every 0.5 s, coloured by dominance.
void draw_pedestrian(cairo_t* cr, const Panel& panel, const navigation::CrossingResult& r,
                     const VehicleReport& report) {
  const auto& sc = report.scenario;
  double next_t = 0.0;
  for (const auto& s : r.trace) {
    if (s.time_s + 1e-9 < next_t) continue;
    next_t += 0.5;
    set(cr, dominance_color(r.dominance));
    cairo_new_sub_path(cr);
    cairo_arc(cr, panel.px(sc.road.crossing_x_m), panel.py(s.pedestrian_y_m), 3.5, 0, 2 * kPi);
    cairo_fill(cr);
  }
}

}  // namespace

std::string crossing_figure_caption(const VehicleReport& report) {
  return "Vehicle at a pedestrian crossing (" + report.scenario.name +
         "), s = " + format_double(report.planner.safety_s) + ", hard safety margin " +
         format_double(report.planner.safety_margin_m) +
         " m. One panel per case: the vehicle's footprint every second (orange, outlined, time "
         "in s above it), its path (orange line), the pedestrian's position every 0.5 s (coloured "
         "by dominance) and the stop line (dashed).";
}

std::string render_crossing_figure(const VehicleReport& report, ImageFormat format) {
  const auto& cases = report.chosen;
  if (cases.empty()) throw InputError("", 0, "crossing figure", "expected at least one case");
  for (const auto& r : cases)
    if (r.trace.empty())
      throw InputError("", 0, "crossing figure", "case " + r.name + " has no trace");
  const auto& sc = report.scenario;
  Bounds b;
  b.add(sc.vehicle_start_x_m - 0.5 * sc.vehicle.length_m, -sc.road.half_width_m - 4.5);
  b.add(sc.road.crossing_x_m + 22.0, sc.road.half_width_m + 2.5);
  const double plot_w = kCrowdWidthPx - kCrowdLeftPx - kCrowdRightPx;
  const double scale = plot_w / (b.x1 - b.x0);
  const double panel_h = (b.y1 - b.y0) * scale;
  const double gap = 62;
  const std::string caption = crossing_figure_caption(report);
  const auto lines = caption_lines(caption);
  const double n = static_cast<double>(cases.size());
  const int height = static_cast<int>(kCrowdTopPx + 20 + n * (panel_h + gap) + 16.0 * lines.size());

  return render(format, kCrowdWidthPx, height, [&](cairo_t* cr) {
    for (std::size_t c = 0; c < cases.size(); ++c) {
      const auto& r = cases[c];
      const double top = kCrowdTopPx + 20 + static_cast<double>(c) * (panel_h + gap);
      set(cr, {0.1, 0.1, 0.1});
      draw_text(cr, case_line(r), kCrowdLeftPx, top - 6, 12, 0.0, 1.0);
      Panel panel(cr, b, kCrowdLeftPx, top, scale);
      panel.frame(c + 1 == cases.size() ? "x along the road (m)" : "", "y (m)");
      panel.clip();
      draw_road(cr, panel, b, report, scale);
      draw_vehicle(cr, panel, r, report, scale);
      draw_pedestrian(cr, panel, r, report);
      panel.unclip();
    }
    const double bar_top = kCrowdTopPx + 20;
    colour_bar(cr, kCrowdLeftPx + plot_w + 18, bar_top, n * panel_h + (n - 1) * gap);
    draw_caption(cr, lines, 20, kCrowdTopPx + 20 + n * (panel_h + gap) - 10);
  });
}

void write_crossing_figure(const VehicleReport& report, const std::filesystem::path& stem) {
  write_file_atomic(stem.string() + ".png", render_crossing_figure(report, ImageFormat::png));
  write_file_atomic(stem.string() + ".svg", render_crossing_figure(report, ImageFormat::svg));
}

}  // namespace pdm::report
