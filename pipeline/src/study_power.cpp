#include "pdm/pipeline/study_power.h"

#include <algorithm>
#include <cmath>

#include "pdm/common/files.h"
#include "pdm/common/progress.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"
#include "pdm/report/report.h"

namespace pdm::pipeline {

namespace {

std::string model_name(regression::PowerModel model) {
  return model == regression::PowerModel::ols ? "ols" : "mixed";
}

std::string power_csv(const regression::PowerResult& r, const StudyPowerJob& job) {
  std::string out = "# pdmkit study-power format_version=1 tool=pdm ";
  out.append(version()).append(" seed=").append(std::to_string(job.options.seed));
  out.append(" studies=").append(std::to_string(job.options.studies));
  out.append(" model=").append(model_name(job.options.model));
  out.append("\nparticipants,videos_per_scenario");
  for (const auto& k : r.keys)
    out.append(",width_").append(k).append(",width_sd_").append(k);
  out.append(",loocv_mae,loocv_mae_sd\n");
  for (const auto& c : r.cells) {
    out.append(std::to_string(c.participants)).append(",");
    out.append(std::to_string(c.videos_per_scenario));
    for (size_t k = 0; k < r.keys.size(); ++k)
      out.append(",")
          .append(format_double(c.mean_width[k]))
          .append(",")
          .append(format_double(c.sd_width[k]));
    out.append(",").append(format_double(c.mean_loocv_mae)).append(",");
    out.append(format_double(c.sd_loocv_mae)).append("\n");
  }
  return out;
}

/// Simulated widths (points) and the fitted curve (line) of one coefficient.
void add_width_series(report::Chart& chart, const regression::PowerResult& r, size_t k,
                      size_t colour) {
  const int videos = r.cells.front().videos_per_scenario;
  report::Series sim{r.keys[k] + " (simulated)", report::SeriesKind::points, {}, {}, {}, {},
                     report::palette(colour)};
  report::Series fit{"", report::SeriesKind::line, {}, {}, {}, {}, report::palette(colour)};
  for (const auto& c : r.cells)
    if (c.videos_per_scenario == videos) {
      sim.x.push_back(c.participants);
      sim.y.push_back(c.mean_width[k]);
    }
  const auto& curve = r.curve(r.keys[k], videos);
  const double lo = sim.x.front(), hi = sim.x.back();
  for (int i = 0; i <= 40; ++i) {
    const double n = lo + (hi - lo) * i / 40.0;
    fit.x.push_back(n);
    fit.y.push_back(curve.predict(n));
  }
  chart.series.push_back(sim);
  chart.series.push_back(fit);
}

report::Figure width_figure(const regression::PowerResult& r,
                            const std::vector<PowerTarget>& targets) {
  report::Chart chart;
  chart.x_label = "participants (6 videos each)";
  chart.y_label = "expected 95 % interval width (dominance per normalised unit)";
  for (size_t k = 0; k < r.keys.size(); ++k)
    add_width_series(chart, r, k, k);
  for (const auto& t : targets)
    chart.reference_lines.push_back({0, t.width, "target " + t.key});
  chart.y_min = 0;
  return {"power_widths",
          "Expected width of the 95 % interval of each coefficient (points: mean over the "
          "simulated studies of each participant count; lines: the fitted curve w² = a + b / "
          "participants) against the number of participants, for the first videos-per-scenario "
          "value of the grid. Dashed: the --target widths.",
          chart};
}

report::Table width_table(const regression::PowerResult& r) {
  report::Table t{{"participants", "videos/scenario"}, {}, {}};
  for (const auto& k : r.keys)
    t.header.push_back("width " + k);
  t.header.emplace_back("LOOCV MAE");
  for (const auto& c : r.cells) {
    std::vector<std::string> row{std::to_string(c.participants),
                                 std::to_string(c.videos_per_scenario)};
    for (double w : c.mean_width)
      row.push_back(format_fixed(w, 4));
    row.push_back(format_fixed(c.mean_loocv_mae, 4));
    t.rows.push_back(row);
  }
  t.right_align.assign(t.header.size(), true);
  return t;
}

/// The sentence for one target and videos value; `curve_text` gets the fitted curve.
std::string target_line(const regression::WidthCurve& curve, const PowerTarget& target,
                        int videos) {
  const auto n = curve.participants_for(target.width);
  std::string line = target.key + " width <= " + format_double(target.width) + " with " +
                     std::to_string(4 * videos) + " videos: ";
  line += n ? std::to_string(*n) + " participants"
            : "not reachable by participants alone (limit " +
                  format_fixed(std::sqrt(std::max(0.0, curve.a)), 4) +
                  " from video-level variation): add videos";
  return line;
}

regression::PowerResult simulate(const StudyPowerJob& job) {
  const auto& o = job.options;
  Progress::set_quiet(!job.progress);
  Progress progress(
      "simulated studies",
      static_cast<long>(o.participants.size() * o.videos_per_scenario.size()) * o.studies);
  auto result = regression::study_power(o, [&] { progress.advance(); });
  progress.finish();
  return result;
}

}  // namespace

StudyPowerSummary run_study_power(const StudyPowerJob& job) {
  ensure_writable_directory(job.out);
  StudyPowerSummary summary;
  summary.result = simulate(job);
  const auto& r = summary.result;
  write_file_atomic(job.out / "power.csv", power_csv(r, job));

  report::Document doc;
  doc.title = "Study size: expected precision by simulation";
  doc.paragraph(std::to_string(job.options.studies) +
                " simulated studies per row (synthetic rater panel, "
                "truth " +
                job.truth_name + ", seed " + std::to_string(job.options.seed) + ", model " +
                model_name(job.options.model) +
                "): mean width of the 95 % interval of each coefficient and mean LOOCV MAE.");
  doc.table(width_table(r));
  doc.figure(width_figure(r, job.targets));
  for (const auto& target : job.targets)
    for (int v : job.options.videos_per_scenario) {
      const auto& curve = r.curve(target.key, v);
      summary.target_lines.push_back(target_line(curve, target, v));
      doc.paragraph(summary.target_lines.back() + " (curve w² = " + format_double(curve.a) + " + " +
                    format_double(curve.b) + " / participants).");
    }
  summary.report_files = report::write_report(doc, job.out, "power");
  return summary;
}

}  // namespace pdm::pipeline
