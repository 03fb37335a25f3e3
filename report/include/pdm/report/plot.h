#pragma once
// Small charts for reports: scatter, line and (grouped) bar series with axis labels, units,
// optional error bars and a legend, drawn with cairo to PNG (image surface) and SVG (SVG
// surface). No captions inside the image: reports put captions beside figures. Output bytes are
// deterministic for the same chart (PNG: cairo's writer; SVG: ids renumbered per document).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pdm::report {

struct Color {
  double r = 0, g = 0, b = 0;  ///< 0..1
};

/// How a series is drawn; a dashed line lets a line it covers show through.
enum class SeriesKind { points, line, dashed_line, bars };

struct Series {
  std::string label;  ///< legend text (empty: not in the legend)
  SeriesKind kind = SeriesKind::points;
  std::vector<double> x, y;
  /// Optional error bars: y_low[i]..y_high[i] (same length as y, or empty).
  std::vector<double> y_low, y_high;
  std::optional<Color> color;  ///< default: the palette colour of the series index
};

/// A straight reference line y = slope · x + offset across the plot (e.g. y = 0, y = x).
struct ReferenceLine {
  double slope = 0;
  double offset = 0;
  std::string label;
};

struct Chart {
  std::string x_label;  ///< with unit, e.g. "predicted dominance d (0..1)"
  std::string y_label;
  std::vector<Series> series;
  /// Categorical x axis: tick i at x = i labelled with this text (bars use x = 0..n-1).
  std::vector<std::string> x_categories;
  std::optional<double> x_min, x_max, y_min, y_max;  ///< default: data range with a margin
  std::vector<ReferenceLine> reference_lines;
  bool legend = true;
  int width_px = 900;
  int height_px = 520;
};

/// Colour-blind-safe palette (Okabe-Ito order).
Color palette(size_t index);
/// The dominance colour of every figure: blue (submissive, d = 0) to red (dominant, d = 1),
/// linear in d, clamped to [0, 1].
Color dominance_color(double d);

std::string render_png(const Chart& chart);  ///< PNG bytes
std::string render_svg(const Chart& chart);  ///< SVG text
/// Writes atomically (temp file + rename).
void write_png(const Chart& chart, const std::filesystem::path& path);
void write_svg(const Chart& chart, const std::filesystem::path& path);

}  // namespace pdm::report
