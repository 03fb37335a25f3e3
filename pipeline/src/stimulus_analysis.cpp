// Stimulus analyses (paper, "Analysis"): narrow-exit times against PDM dominance and top-down
// trajectory figures. The runs are re-simulated from the manifest (deterministic, so they equal
// the rendered runs) instead of parsed back from the trajectory CSVs.
#include "pdm/pipeline/stimulus_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/pipeline/stimulus_build.h"
#include "pdm/regression/model.h"
#include "pdm/report/plot.h"
#include "pdm/scenarios/run.h"
#include "pdm/study/manifest.h"

namespace pdm::pipeline {

using namespace pdm::report;  // figures and documents
namespace fs = std::filesystem;

namespace {

struct VariantRun {
  const study::ManifestEntry* entry = nullptr;
  double dominance = 0;
  scenarios::Scenario scenario;
  scenarios::RunResult run;
};

std::vector<VariantRun> run_variants(const study::Manifest& m, const std::string& scenario_id,
                                     const AnalysisOptions& options) {
  const regression::Model model = regression::paper_model();
  std::vector<VariantRun> out;
  for (const auto& e : m.entries) {
    if (e.scenario != scenario_id) continue;
    VariantRun v;
    v.entry = &e;
    v.dominance = model.predict(e.parameters);
    const auto overrides =
        e.render_json ? overrides_from_render_json(*e.render_json) : std::vector<std::string>{};
    v.scenario = entry_scenario(e, overrides, options.scenario_dir);
    v.run = scenarios::run_scenario(v.scenario);
    out.push_back(std::move(v));
  }
  return out;
}

// The figures' dominance colour, over the set's range of dominance.
Color dominance_color(double d, double lo, double hi) {
  return report::dominance_color(hi > lo ? (d - lo) / (hi - lo) : 0.5);
}

// Indices of the most dominant and most submissive question variants.
std::pair<std::size_t, std::size_t> extremes(const std::vector<VariantRun>& runs) {
  std::size_t dom = runs.size(), sub = runs.size();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (runs[i].entry->role != study::VideoRole::question) continue;
    if (dom == runs.size() || runs[i].dominance > runs[dom].dominance) dom = i;
    if (sub == runs.size() || runs[i].dominance < runs[sub].dominance) sub = i;
  }
  return {dom, sub};
}

std::string fixed(double v, int decimals) {
  return format_fixed(v, decimals);
}

void write_chart(const Chart& chart, const fs::path& stem, std::vector<fs::path>& files) {
  write_png(chart, fs::path(stem.string() + ".png"));
  write_svg(chart, fs::path(stem.string() + ".svg"));
  files.push_back(stem.string() + ".png");
  files.push_back(stem.string() + ".svg");
}

/// The extent of everything drawn, in metres.
struct Extent {
  double x0 = 1e18, x1 = -1e18, y0 = 1e18, y1 = -1e18;
  void add(double x, double y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
};

void add_walls(Chart& chart, const scenarios::Scenario& scenario, Extent& extent) {
  bool walls_labelled = false;
  for (const auto& o : scenario.obstacles) {
    Series w;
    w.label = walls_labelled ? "" : "walls";
    walls_labelled = true;
    w.kind = SeriesKind::line;
    w.color = Color{0.1, 0.1, 0.1};
    for (auto p : o.vertices) {
      w.x.push_back(p.x);
      w.y.push_back(p.y);
      extent.add(p.x, p.y);
    }
    if (o.vertices.size() > 2) {
      w.x.push_back(o.vertices.front().x);
      w.y.push_back(o.vertices.front().y);
    }
    chart.series.push_back(std::move(w));
  }
}

/// The highlighted agent's path in every variant, coloured by its dominance among the questions.
void add_variant_paths(Chart& chart, const std::vector<VariantRun>& runs, Extent& extent) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& r : runs)
    if (r.entry->role == study::VideoRole::question) {
      lo = std::min(lo, r.dominance);
      hi = std::max(hi, r.dominance);
    }
  const auto [dom, sub] = extremes(runs);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& r = runs[i];
    Series s;
    s.kind = SeriesKind::line;
    const bool ref = r.entry->role == study::VideoRole::reference;
    s.color = ref ? Color{0.55, 0.55, 0.55} : dominance_color(r.dominance, lo, hi);
    if (ref) s.label = "reference (defaults), d = " + fixed(r.dominance, 2);
    if (i == dom) s.label = "most dominant " + r.entry->id + ", d = " + fixed(r.dominance, 2);
    if (i == sub) s.label = "most submissive " + r.entry->id + ", d = " + fixed(r.dominance, 2);
    const auto& t = r.run.trajectory;
    for (std::size_t f = 0; f < t.frame_count(); ++f) {
      const auto p = t.position(f, r.scenario.highlighted);
      s.x.push_back(p.x);
      s.y.push_back(p.y);
      extent.add(p.x, p.y);
    }
    chart.series.push_back(std::move(s));
  }
}

void add_start_and_goal(Chart& chart, const scenarios::Scenario& scenario, Extent& extent) {
  const auto& h = scenario.highlighted_agent();
  Series start{"S (start)", SeriesKind::points, {h.start.x}, {h.start.y}, {}, {}, Color{0, 0.6, 0}};
  extent.add(h.start.x, h.start.y);
  chart.series.push_back(start);
  if (h.goal) {
    Series goal{"G (goal)", SeriesKind::points, {h.goal->x}, {h.goal->y}, {},
                {},         Color{0.9, 0.6, 0}};
    extent.add(h.goal->x, h.goal->y);
    chart.series.push_back(goal);
  }
}

/// Equal metres per pixel on both axes (approximately: the plot area is the image less margins).
void set_equal_scale(Chart& chart, const Extent& e) {
  const double margin = 1.0, aspect = (chart.height_px - 110.0) / (chart.width_px - 130.0);
  double w = e.x1 - e.x0 + 2 * margin, hgt = e.y1 - e.y0 + 2 * margin;
  if (hgt / w < aspect)
    hgt = w * aspect;
  else
    w = hgt / aspect;
  const double cx = 0.5 * (e.x0 + e.x1), cy = 0.5 * (e.y0 + e.y1);
  chart.x_min = cx - w / 2;
  chart.x_max = cx + w / 2;
  chart.y_min = cy - hgt / 2;
  chart.y_max = cy + hgt / 2;
}

Chart trajectory_chart(const std::vector<VariantRun>& runs) {
  Chart chart;
  chart.x_label = "x (m)";
  chart.y_label = "y (m)";
  chart.width_px = 900;
  chart.height_px = 700;
  Extent extent;
  add_walls(chart, runs.front().scenario, extent);
  add_variant_paths(chart, runs, extent);
  add_start_and_goal(chart, runs.front().scenario, extent);
  set_equal_scale(chart, extent);
  return chart;
}

/// Exit time against dominance for the narrow exit: exit_times.csv and the chart's series.
Chart exit_time_chart(const std::vector<VariantRun>& runs, const fs::path& dir,
                      StimulusAnalysis& out) {
  std::ostringstream csv;
  csv << "id,role,dominance,exit_time_s,arrival_time_s\n";
  Series q{"question variants", SeriesKind::points, {}, {}, {}, {}, Color{0.2, 0.2, 0.8}};
  Series ref{"reference (defaults)", SeriesKind::points, {}, {}, {}, {}, Color{0.5, 0.5, 0.5}};
  for (const auto& r : runs) {
    const auto& s = r.run.summary;
    const bool is_ref = r.entry->role == study::VideoRole::reference;
    out.exit_times.push_back({r.entry->id, is_ref, r.dominance, s.highlighted_exit_time_s});
    csv << r.entry->id << ',' << study::to_string(r.entry->role) << ','
        << format_double(r.dominance) << ','
        << (s.highlighted_exit_time_s ? format_double(*s.highlighted_exit_time_s) : "") << ','
        << (s.highlighted_arrival_time_s ? format_double(*s.highlighted_arrival_time_s) : "")
        << '\n';
    if (!s.highlighted_exit_time_s) continue;
    (is_ref ? ref : q).x.push_back(r.dominance);
    (is_ref ? ref : q).y.push_back(*s.highlighted_exit_time_s);
  }
  write_file_atomic(dir / "exit_times.csv", csv.str());
  out.files.push_back(dir / "exit_times.csv");

  Chart chart;
  chart.x_label = "PDM dominance d (paper model, D \u00b7 x)";
  chart.y_label = "exit time of the highlighted agent (s)";
  const auto [dom, sub] = extremes(runs);
  if (dom < runs.size()) {
    out.most_dominant_id = runs[dom].entry->id;
    out.most_submissive_id = runs[sub].entry->id;
    const auto td = runs[dom].run.summary.highlighted_exit_time_s;
    const auto ts = runs[sub].run.summary.highlighted_exit_time_s;
    if (td && ts && *ts > 0) {
      out.exit_ratio = *td / *ts;
      Series ends{"most dominant / most submissive: " + fixed(*td, 2) + " s / " + fixed(*ts, 2) +
                      " s = " + fixed(*out.exit_ratio, 2) + " (" +
                      fixed(100.0 * (1.0 - *out.exit_ratio), 0) + " % sooner)",
                  SeriesKind::line,
                  {runs[sub].dominance, runs[dom].dominance},
                  {*ts, *td},
                  {},
                  {},
                  Color{0.85, 0.2, 0.2}};
      chart.series.push_back(std::move(ends));
    }
  }
  chart.series.push_back(std::move(q));
  if (!ref.x.empty()) chart.series.push_back(std::move(ref));
  return chart;
}

}  // namespace

StimulusAnalysis analyse_stimuli(const fs::path& set_dir, const AnalysisOptions& options) {
  const study::Manifest m = study::read_manifest(set_dir / "manifest.json");
  StimulusAnalysis out;
  const fs::path dir = set_dir / "analysis";
  ensure_writable_directory(dir);
  const auto ids = m.scenarios();
  auto has = [&](const char* id) { return std::find(ids.begin(), ids.end(), id) != ids.end(); };

  if (has("narrow_exit")) {
    const auto runs = run_variants(m, "narrow_exit", options);
    write_chart(exit_time_chart(runs, dir, out), dir / "exit_times", out.files);
    write_chart(trajectory_chart(runs), dir / "trajectories_NE", out.files);
  }
  if (has("standing_group")) {
    const auto runs = run_variants(m, "standing_group", options);
    write_chart(trajectory_chart(runs), dir / "trajectories_SG", out.files);
  }
  return out;
}

}  // namespace pdm::pipeline
