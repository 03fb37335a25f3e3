// `pdm reproduce`: the report (run/report/): the paper's tables and figures beside this run's,
// one page per scenario with the stimulus videos, CSV tables, and the separate timing page.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/motion_parameters.h"
#include "pdm/common/text.h"
#include "pdm/regression/model.h"
#include "pdm/report/report.h"
#include "pdm/study/manifest.h"
#include "reproduce_internal.h"

namespace pdm::pipeline::reproduce_detail {

using namespace pdm::report;  // figures and documents

namespace fs = std::filesystem;

namespace {

std::string fx(double v, int decimals = 3) {
  return format_fixed(v, decimals);
}
std::string interval(const Json& pair, int decimals = 3) {
  if (!pair.is_array() || pair.size() != 2) return "-";
  return "[" + fx(pair[0].get<double>(), decimals) + ", " + fx(pair[1].get<double>(), decimals) +
         "]";
}
std::string opt_number(const std::string& text, int decimals = 3) {
  const auto v = parse_double(text);
  return v ? fx(*v, decimals) : "-";
}

Table make_table(std::vector<std::string> header, size_t left_columns = 1) {
  Table t;
  t.header = std::move(header);
  t.right_align.assign(t.header.size(), true);
  for (size_t j = 0; j < left_columns && j < t.right_align.size(); ++j)
    t.right_align[j] = false;
  return t;
}

void copy_file_atomic(const fs::path& from, const fs::path& to) {
  write_file_atomic(to, read_file(from));
}

/// A figure another stage drew: copied to report/figures/<name> and shown, when it exists.
void add_copied_figure(Document& doc, const fs::path& from, const fs::path& report,
                       const std::string& name, const std::string& caption) {
  if (!fs::exists(from)) return;
  copy_file_atomic(from, report / "figures" / name);
  doc.image({"figures/" + name, caption});
}

struct Inputs {
  fs::path run;
  study::Manifest design;  ///< the set's manifest (with video hashes)
  Json ratings, labels, fit, analyses, identify, navigation, vehicle;
  CsvTable reliability;
  std::map<std::string, Json> fit_by_video;
};

Inputs read_inputs(const fs::path& run) {
  Inputs in;
  in.run = run;
  in.design = study::read_manifest(run / "set" / "manifest.json");
  in.ratings = read_json_file(run / "ratings" / "summary.json");
  in.labels = read_json_file(run / "labels" / "summary.json");
  in.fit = read_json_file(run / "fit" / "summary.json");
  in.analyses = read_json_file(run / "analyses" / "summary.json");
  in.identify = read_json_file(run / "identify" / "summary.json");
  in.navigation = read_json_file(run / "navigation" / "summary.json");
  in.vehicle = read_json_file(run / "vehicle" / "summary.json");
  const fs::path rel = run / "labels" / "reliability.csv";
  in.reliability = parse_csv_table(read_file(rel), rel.string());
  for (const auto& v : in.fit["videos"])
    in.fit_by_video[v["video"].get<std::string>()] = v;
  return in;
}

void intro(Document& doc, const Inputs& in, const ReproduceOptions& o, const RunSizes& sz) {
  doc.paragraph(
      "This report is written by `pdm reproduce" + std::string(o.quick ? " --quick" : "") +
      (o.seed != 1 ? " --seed " + std::to_string(o.seed) : std::string()) +
      "` (pdmkit). It runs the perception study of Randhavane et al., \"Pedestrian Dominance "
      "Modeling for Socially-Aware Robot Navigation\" (ICRA 2019) end to end and shows the "
      "paper's results beside this run's. Seed " +
      std::to_string(o.seed) + "; stimulus videos " + std::to_string(sz.width) + "x" +
      std::to_string(sz.height) + " per half" +
      (sz.overrides.empty() ? std::string(", full scenario length")
                            : ", scenario overrides " + sz.overrides.front()) +
      (o.quick ? " (--quick: a small smoke-test run, not the study's size)" : "") + "; " +
      std::to_string(in.design.entries.size()) + " videos; " + std::to_string(sz.participants) +
      " participant slots.");
  if (in.ratings.value("synthetic", false))
    doc.paragraph(
        "THE RATINGS IN THIS RUN ARE SYNTHETIC. No people rated these videos: the answers come "
        "from pdmkit's synthetic rater panel (docs/model.md) whose truth is the paper's own PDM "
        "(D = 0.01, -0.07, -0.41, 0.05, 0.14), with per-video model error (sd " +
        fx(in.ratings["rater_model"]["video_sd"].get<double>(), 2) + "), per-rater leniency (sd " +
        fx(in.ratings["rater_model"]["leniency_sd"].get<double>(), 2) +
        "), Beta-Binomial answer noise and " +
        fx(100 * in.ratings["rater_model"]["careless_share"].get<double>(), 0) +
        " % careless participants (" + std::to_string(in.ratings["careless"].get<int>()) + " of " +
        std::to_string(in.ratings["participants"].get<int>()) +
        "). Agreement with the paper therefore shows that the pipeline recovers a known model "
        "from study-sized data, not that people perceive dominance this way. Run `pdm reproduce "
        "--ratings FILE...` with real MTurk or site exports to fit real perceptions.");
  else {
    std::string files;
    for (const auto& f : in.ratings["files"])
      files += (files.empty() ? "" : ", ") + f["file"].get<std::string>() + " (SHA-256 " +
               f["sha256"].get<std::string>().substr(0, 12) + "...)";
    doc.paragraph("The ratings are real exports given with --ratings: " + files + ".");
  }
}

void stages_section(Document& doc, const fs::path& run) {
  doc.heading("Stages");
  Table t = make_table({"stage", "result"}, 2);
  for (const auto& name : reproduce_stage_names()) {
    if (name == "report") continue;
    const Json m = read_json_file(run / "stages" / (name + ".json"));
    const std::string result =
        (m.value("skipped", false) ? "skipped: " : "done: ") + m.value("note", "");
    t.rows.push_back({name, result});
  }
  doc.table(t);
}

void ranges_section(Document& doc, const Inputs& in) {
  doc.heading("Motion parameter ranges (paper, Table \"Values of Motion Parameters\")");
  Table t =
      make_table({"parameter", "unit", "paper min", "paper max", "paper default (reference video)",
                  "this run: drawn min", "this run: drawn max"},
                 2);
  for (size_t k = 0; k < kMotionParameterCount; ++k) {
    double lo = 1e300, hi = -1e300;
    for (const auto& e : in.design.entries)
      if (e.role == study::VideoRole::question)
        lo = std::min(lo, e.parameters[k]), hi = std::max(hi, e.parameters[k]);
    const auto& info = kMotionParameters[k];
    t.rows.push_back({std::string(info.label), std::string(info.unit), format_double(info.min),
                      format_double(info.max), format_double(info.default_value), fx(lo), fx(hi)});
  }
  doc.table(t);
  doc.paragraph(
      "Each question video's highlighted agent draws the five values uniformly in the "
      "paper's ranges (seeded; Max Neighbors rounded to an integer); the reference "
      "video uses the defaults. Full list: tables/manifest.json.");
}

Figure coefficient_chart(const Json& coefficients) {
  const auto paper = regression::paper_model().coefficients.d;
  Chart c;
  c.x_label = "motion parameter (normalised by its half range)";
  c.y_label = "coefficient D_k (dominance per normalised unit)";
  Series fitted{
      "this run: fitted D (bootstrap interval over videos)", SeriesKind::bars, {}, {}, {}, {}, {}};
  Series published{"paper: D", SeriesKind::bars, {}, {}, {}, {}, {}};
  size_t k = 0;
  for (const auto& row : coefficients) {
    if (row["key"] == "intercept") continue;
    c.x_categories.push_back(row["key"].get<std::string>());
    fitted.x.push_back(static_cast<double>(k));
    fitted.y.push_back(row["estimate"].get<double>());
    const Json& ci = row.contains("ci_bootstrap_videos") ? row["ci_bootstrap_videos"] : row["ci_t"];
    fitted.y_low.push_back(ci[0].get<double>());
    fitted.y_high.push_back(ci[1].get<double>());
    published.x.push_back(static_cast<double>(k));
    published.y.push_back(paper[k]);
    ++k;
  }
  c.series = {fitted, published};
  c.reference_lines = {{0, 0, ""}};
  return {"coefficients",
          "PDM coefficients: the paper's published D (orange) beside this run's fit (blue, with "
          "the percentile bootstrap interval over videos). Horizontal axis: the five motion "
          "parameters; vertical axis: change in dominance d (0..1 scale) per half range of the "
          "parameter.",
          c};
}

void coefficients_section(Document& doc, const Inputs& in) {
  doc.heading("Pedestrian Dominance Model: coefficients");
  const auto paper = regression::paper_model().coefficients.d;
  const double level = 100 * in.fit["confidence"].get<double>();
  Table t = make_table({"parameter", "paper D", "this run", "CI (t, " + fx(level, 0) + " %)",
                        "CI (bootstrap videos)", "CI (bootstrap raters)", "same sign as paper"});
  size_t k = 0;
  for (const auto& row : in.fit["coefficients"]) {
    if (row["key"] == "intercept") continue;
    const double est = row["estimate"].get<double>();
    const bool same = (est > 0) == (paper[k] > 0);
    t.rows.push_back(
        {std::string(kMotionParameters[k].label), fx(paper[k], 2), fx(est, 3),
         interval(row["ci_t"]),
         row.contains("ci_bootstrap_videos") ? interval(row["ci_bootstrap_videos"]) : "-",
         row.contains("ci_bootstrap_raters") ? interval(row["ci_bootstrap_raters"]) : "-",
         same ? "yes" : "no"});
    ++k;
  }
  doc.table(t);
  doc.paragraph(
      "Fit: d = D . x without intercept (the paper's form), x_k = (P_k - default_k) / "
      "half_range_k, n = " +
      std::to_string(in.fit["n"].get<int>()) + " question videos, " +
      std::to_string(in.fit["bootstrap_replicates"].get<int>()) +
      " bootstrap replicates (percentile intervals). Uncentred R² = " +
      fx(in.fit["r2_uncentred"].get<double>()) +
      ", centred R² = " + fx(in.fit["r2_centred"].get<double>()) +
      ". The paper's signs: Planning Horizon and Max Neighbors negative, Radius and Pref Speed "
      "positive (Neighbor Dist, 0.01, is near zero in the paper). The full fit "
      "report (residuals, leverage, variance split) is in ../fit/.");
  doc.figure(coefficient_chart(in.fit["coefficients"]));
}

void loocv_section(Document& doc, const Inputs& in) {
  doc.heading("Leave-one-out cross-validation");
  const double mae = in.fit["loocv_mae"].get<double>();
  Table t = make_table({"quantity", "paper", "this run"});
  t.rows.push_back({"videos (data points)", "48", std::to_string(in.fit["n"].get<int>())});
  t.rows.push_back({"LOOCV mean absolute error |d_user - d_PDM|", "0.15", fx(mae)});
  t.rows.push_back({"accuracy, 1 - MAE", "~85 %", fx(100 * (1 - mae), 1) + " %"});
  t.rows.push_back({"LOOCV RMSE", "-", fx(in.fit["loocv_rmse"].get<double>())});
  doc.table(t);

  Chart c;
  c.x_label = "question video (scenario code and number)";
  c.y_label = "dominance d (0..1)";
  Series user{"user-obtained d (study labels)", SeriesKind::bars, {}, {}, {}, {}, {}};
  Series pdm{"PDM prediction (LOOCV)", SeriesKind::bars, {}, {}, {}, {}, {}};
  size_t i = 0;
  for (const auto& v : in.fit["videos"]) {
    c.x_categories.push_back(v["video"].get<std::string>());
    user.x.push_back(static_cast<double>(i));
    user.y.push_back(v["d"].get<double>());
    pdm.x.push_back(static_cast<double>(i));
    pdm.y.push_back(v["loocv"].get<double>());
    ++i;
  }
  c.series = {user, pdm};
  c.width_px = std::max(900, 22 * static_cast<int>(i) + 120);
  c.y_min = std::min(0.0, *std::min_element(pdm.y.begin(), pdm.y.end()) - 0.05);
  c.y_max = std::max(1.0, *std::max_element(pdm.y.begin(), pdm.y.end()) + 0.05);
  doc.figure({"dominance_values",
              "Dominance Values (the paper's figure, here for all " + std::to_string(i) +
                  " videos): the label d of each question video from the (synthetic or real) "
                  "study, blue, beside the leave-one-out PDM prediction, orange (the model "
                  "fitted to the other videos). Horizontal axis: video id; vertical axis: "
                  "dominance on the label's 0..1 scale.",
              c});
}

Json coefficient_json(const regression::Coefficient& c) {
  return {{"key", c.key},
          {"estimate", c.estimate},
          {"std_error", c.std_error},
          {"ci_low", c.ci_low},
          {"ci_high", c.ci_high}};
}

regression::Coefficient coefficient_of(const Json& j) {
  regression::Coefficient c;
  c.key = j["key"].get<std::string>();
  c.estimate = j["estimate"].get<double>();
  c.std_error = j["std_error"].get<double>();
  c.t_value = c.estimate / c.std_error;
  c.ci_low = j["ci_low"].get<double>();
  c.ci_high = j["ci_high"].get<double>();
  return c;
}

void rater_models_section(Document& doc, const Inputs& in) {
  add_model_comparison(doc, comparison_from_json(in.fit["rater_models"]));
  doc.paragraph(
      "With synthetic ratings the three models see the panel's truth through different "
      "lenses: the panel's answers are Beta-Binomial, not a cumulative link model, so the "
      "CLMM's latent coefficients have no true value here and only its implied slopes compare "
      "with D; its intervals ignore the video effect, which the LMM models.");
}

void reliability_section(Document& doc, const Inputs& in) {
  doc.heading("Reliability of the four items");
  Table t = make_table({"scope", "videos", "complete ratings", "raters", "Cronbach's alpha",
                        "ICC(1) single rating", "ICC(1,k) video mean", "k0"});
  const auto col = [&](const CsvRecord& r, const char* name) {
    const auto j = in.reliability.column(name);
    return j && *j < r.fields.size() ? r.fields[*j] : std::string();
  };
  for (const auto& r : in.reliability.rows)
    t.rows.push_back({col(r, "scope"), col(r, "videos"), col(r, "ratings"), col(r, "raters"),
                      opt_number(col(r, "cronbach_alpha")), opt_number(col(r, "icc1")),
                      opt_number(col(r, "icc1k")), opt_number(col(r, "k0"), 1)});
  doc.table(t);
  std::string excluded;
  for (const auto& [reason, n] : in.labels["excluded_by_reason"].items())
    excluded += (excluded.empty() ? "" : ", ") + reason + " " + std::to_string(n.get<int>());
  doc.paragraph(
      "Items: Dominant, Confident, Submissive and Withdrawn (the last two reversed), 1..5. "
      "Label d = ((V_dom + V_conf + 6 - V_sub + 6 - V_with) - 4) / 16 per video. Alpha over the "
      "complete (rater, video) records; one-way random ICC over videos of the per-rater d. "
      "Assignments imported: " +
      std::to_string(in.labels["assignments"].get<int>()) + ", used " +
      std::to_string(in.labels["included"].get<int>()) +
      (excluded.empty() ? std::string(", none flagged") : ", flagged: " + excluded) +
      ". The paper does not report these figures.");
}

void trajectories_section(Document& doc, const Inputs& in, const fs::path& report) {
  doc.heading("Trajectories (paper, Figure \"trajectories\")");
  for (const auto& [code, name] : std::vector<std::pair<std::string, std::string>>{
           {"SG", "Standing Group"}, {"NE", "Narrow Exit"}}) {
    add_copied_figure(
        doc, in.run / "set" / "analysis" / ("trajectories_" + code + ".png"), report,
        "trajectories_" + code + ".png",
        name +
            ": top-down paths of the highlighted agent in every variant, coloured from "
            "blue (least dominant under the paper's PDM) to red (most dominant), the "
            "reference run in grey, walls black, S start and G goal; both axes in "
            "metres at equal scale. The paper: dominant pedestrians take more direct "
            "paths and pass through groups; submissive ones are diverted around them.");
  }
}

void exit_section(Document& doc, const Inputs& in, const fs::path& report) {
  doc.heading("Narrow exit: time to exit against dominance");
  const Json& a = in.analyses;
  Table t = make_table({"video", "PDM dominance (paper's D . x)", "exit time (s)"});
  for (const auto& r : a["exit_times"])
    t.rows.push_back(
        {r["id"].get<std::string>(), fx(r["dominance"].get<double>()),
         r["exit_time_s"].is_null() ? "did not exit" : fx(r["exit_time_s"].get<double>(), 2)});
  if (a["exit_ratio"].is_null())
    doc.paragraph(
        "Paper: the most dominant agent took 54 % less time to exit than the most submissive. "
        "This run: no ratio, because an extreme variant did not cross the exit line within the "
        "run's duration (--quick cuts every scenario short).");
  else {
    const double ratio = a["exit_ratio"].get<double>();
    doc.paragraph(
        "Paper: the most dominant agent took 54 % less time to exit than the most "
        "submissive. This run: the most dominant variant (" +
        a["most_dominant"].get<std::string>() + ") took " + fx(100 * std::abs(1 - ratio), 0) +
        (ratio <= 1 ? " % less" : " % more") + " time than the most submissive (" +
        a["most_submissive"].get<std::string>() + "), ratio " + fx(ratio, 2) +
        (ratio <= 1 ? "."
                    : ": in this run's single crowd the dominant variant was slower, the "
                      "opposite of the paper (docs/scenarios.md: exit times over crowd seeds)."));
  }
  doc.table(t);
  add_copied_figure(
      doc, in.run / "set" / "analysis" / "exit_times.png", report, "exit_times.png",
      "Narrow exit: exit time of the highlighted agent (vertical axis, s) against its "
      "PDM dominance (horizontal axis, paper's D . x), one point per variant, the "
      "reference marked; the line joins the most submissive and most dominant "
      "variants.");
}

void identify_section(Document& doc, const Inputs& in, const fs::path& report) {
  const Json& s = in.identify;  // the identify stage's summary
  doc.heading("Identification on real trajectories (ETH)");
  if (s.value("skipped", false)) {
    doc.paragraph("Skipped: " + s.value("reason", std::string()) + ".");
    return;
  }
  const Json& q = s["dominance_quantiles"];
  doc.paragraph(
      "Input: " + s["source"].get<std::string>() + " (SHA-256 " +
      s["source_sha256"].get<std::string>().substr(0, 16) + "...)" +
      (s["frames_used"].get<int>() > 0
           ? ", first " + std::to_string(s["frames_used"].get<int>()) + " annotated frames"
           : std::string(", all frames")) +
      ". " + std::to_string(s["pedestrians"].get<int>()) + " pedestrians over " +
      std::to_string(s["frames"].get<int>()) + " frames; " +
      std::to_string(s["with_identified_parameter"].get<int>()) +
      " of them with at least one parameter clearly identified. Estimated dominance (paper's "
      "model), min / quartiles / max: " +
      fx(q[0].get<double>()) + " / " + fx(q[1].get<double>()) + " / " + fx(q[2].get<double>()) +
      " / " + fx(q[3].get<double>()) + " / " + fx(q[4].get<double>()) +
      ". The timing table in the paper's layout (wall-clock) is on the timing page. "
      "Per-pedestrian estimates: tables/eth_pedestrians.csv.");
  add_copied_figure(
      doc, in.run / "identify" / "out" / "tracks.png", report, "eth_tracks.png",
      "ETH sequence, top view (metres, world frame of the annotation): every track "
      "coloured by the pedestrian's estimated dominance at each frame (blue submissive, "
      "red dominant).");
}

/// One row per navigation scenario of navigation/summary.json.
Table navigation_table(const Json& summary) {
  Table t = make_table({"scenario", "runs", "success", "collisions", "time to goal (median, s)",
                        "path length ratio", "min distance (smallest / median, m)",
                        "personal-zone time (mean, s)", "|d_robot - d_des| estimated / true"});
  for (const auto& s : summary)
    t.rows.push_back({s["scenario"].get<std::string>(), std::to_string(s["runs"].get<int>()),
                      fx(s["success_rate"].get<double>()), fx(s["collision_rate"].get<double>()),
                      fx(s["time_to_goal_median_s"].get<double>(), 2),
                      fx(s["path_length_ratio_median"].get<double>()),
                      fx(s["min_distance_min_m"].get<double>()) + " / " +
                          fx(s["min_distance_median_m"].get<double>()),
                      fx(s["personal_time_mean_s"].get<double>(), 2),
                      fx(s["gap_estimated_mean"].get<double>(), 4) + " / " +
                          fx(s["gap_true_mean"].get<double>(), 4)});
  return t;
}

/// Per scenario, the complementarity over time of its first seeded run.
void add_navigation_charts(Document& doc, const Json& summary) {
  for (const auto& s : summary) {
    Chart c;
    c.x_label = "time (s)";
    c.y_label = "dominance (0..1)";
    Series robot{"robot's own d", SeriesKind::line, {}, {}, {}, {}, {}};
    Series est{
        "d_des from estimated pedestrian dominance", SeriesKind::dashed_line, {}, {}, {}, {}, {}};
    Series truth{"d_des from true pedestrian dominance", SeriesKind::line, {}, {}, {}, {}, {}};
    for (const auto& p : s["first_run_samples"]) {
      const double time = p[0].get<double>();
      robot.x.push_back(time), robot.y.push_back(p[1].get<double>());
      if (!p[2].is_null()) est.x.push_back(time), est.y.push_back(p[2].get<double>());
      truth.x.push_back(time), truth.y.push_back(p[3].get<double>());
    }
    if (robot.x.empty()) continue;
    c.series = {robot, est, truth};
    c.y_min = 0, c.y_max = 1;
    const std::string name = s["scenario"].get<std::string>();
    doc.figure(
        {"navigation_" + name,
         "Complementarity over time in the first seeded run of " + name +
             ": the robot's dominance under the PDM (blue) and the desired complementary "
             "dominance d_des from the estimated (orange, dashed, from the first estimate on) "
             "and the true (green) pedestrian dominance. Horizontal axis: simulated time, s; "
             "vertical: dominance 0..1.",
         c});
  }
}

void navigation_section(Document& doc, const Inputs& in) {
  doc.heading("Robot navigation with complementary dominance");
  doc.table(navigation_table(in.navigation));
  doc.paragraph(
      "One robot per run among the scenario's pedestrians (parameters drawn per seed); every 2 s "
      "it re-estimates the pedestrians' dominance from noisy tracks (sigma 0.05 m) with the "
      "identification runtime and takes the complementary parameters for d_des = mean(1 - d_i). "
      "A reduced number of seeded runs per scenario (docs/navigation.md reports 100). The paper "
      "shows this qualitatively; it gives no numbers to compare with.");
  add_navigation_charts(doc, in.navigation);
}

void vehicle_section(Document& doc, const Inputs& in) {
  doc.heading("Vehicle at a pedestrian crossing");
  Table t = make_table({"pedestrian", "dominance", "s", "decision", "min clearance (m)",
                        "min speed before crossing (m/s)", "collision"});
  for (const auto& r : in.vehicle["sweep"])
    t.rows.push_back({r["case"].get<std::string>(), fx(r["dominance"].get<double>(), 2),
                      fx(r["s"].get<double>(), 2), r["decision"].get<std::string>(),
                      fx(r["min_clearance_m"].get<double>(), 2),
                      fx(r["min_speed_before_crossing_mps"].get<double>(), 2),
                      r["collision"].get<bool>() ? "yes" : "no"});
  doc.table(t);
  doc.paragraph(
      "The paper's two cases: a dominant pedestrian keeps walking and the vehicle stops; a "
      "submissive one waits and the vehicle continues. Proximity cost C_ped exp(-s d_i - "
      "|p_i - p_v|), swept over the safety variable s (s = 0 ignores dominance). Vehicle " +
      fx(in.vehicle["vehicle_speed_mps"].get<double>(), 1) + " m/s, scenario " +
      in.vehicle["scenario"].get<std::string>() + ".");
}

void scenario_pages(Document& index, const Inputs& in, const fs::path& report) {
  index.heading("Stimulus videos, one page per scenario");
  for (const auto& scenario : in.design.scenarios()) {
    const std::string code = study::scenario_code(scenario);
    Document page;
    page.title = "Scenario " + code + " (" + scenario + "): stimulus videos";
    page.link({"index", "Back to the report", "", "report"});
    page.paragraph(
        "Each video shows the reference agent (defaults, left) beside the question "
        "agent (right) in the same crowd; the highlighted agent is the one whose "
        "parameters vary. Videos play from ../set/videos/ (they are not part of the "
        "committed reference; their SHA-256 are in videos.sha256).");
    Table t = make_table({"video", "Neighbor Dist (m)", "Max Neighbors", "Planning Horizon (s)",
                          "Radius (m)", "Pref Speed (m/s)", "label d", "PDM LOOCV"});
    for (const auto& e : in.design.entries) {
      if (e.scenario != scenario) continue;
      std::vector<std::string> row{e.id};
      for (double p : e.parameters)
        row.push_back(format_double(p));
      const auto it = in.fit_by_video.find(e.id);
      row.push_back(it == in.fit_by_video.end() ? "-" : fx(it->second["d"].get<double>()));
      row.push_back(it == in.fit_by_video.end() ? "-" : fx(it->second["loocv"].get<double>()));
      t.rows.push_back(row);
    }
    page.table(t);
    for (const auto& e : in.design.entries) {
      if (e.scenario != scenario) continue;
      const auto it = in.fit_by_video.find(e.id);
      std::string caption =
          e.id + (e.role == study::VideoRole::reference ? ": reference video (default parameters)"
                                                        : ": question video");
      if (it != in.fit_by_video.end())
        caption += ", label d = " + fx(it->second["d"].get<double>()) +
                   ", PDM LOOCV prediction = " + fx(it->second["loocv"].get<double>());
      page.video({"../set/" + e.video, caption});
    }
    write_report(page, report, "scenario_" + code);
    index.link({"scenario_" + code, "Scenario " + code + " (" + scenario + ")",
                "— the 13 videos playable in place, parameters, labels", ""});
  }
}

void tables_section(Document& doc, const Inputs& in, const fs::path& report) {
  doc.heading("Tables and files");
  std::vector<std::pair<std::string, fs::path>> copies{
      {"labels.csv", in.run / "labels" / "labels.csv"},
      {"reliability.csv", in.run / "labels" / "reliability.csv"},
      {"loocv.csv", in.run / "fit" / "loocv.csv"},
      {"model.json", in.run / "fit" / "model.json"},
      {"exit_times.csv", in.run / "set" / "analysis" / "exit_times.csv"},
      {"vehicle_sweep.csv", in.run / "vehicle" / "sweep.csv"},
      {"manifest.json", in.run / "set" / "manifest.json"},
      {"plan.csv", in.run / "plan.csv"}};
  for (const auto& name : navigation_scenarios())
    copies.push_back(
        {"navigation_" + name + "_runs.csv", in.run / "navigation" / name / "runs.csv"});
  if (fs::exists(in.run / "identify" / "out" / "pedestrians.csv"))
    copies.push_back({"eth_pedestrians.csv", in.run / "identify" / "out" / "pedestrians.csv"});
  std::string list;
  for (const auto& [name, from] : copies) {
    if (!fs::exists(from)) continue;
    copy_file_atomic(from, report / "tables" / name);
    list += (list.empty() ? "" : ", ") + ("tables/" + name);
  }
  std::string sums;
  for (const auto& e : in.design.entries)
    if (e.video_sha256) sums += *e.video_sha256 + "  " + e.video + "\n";
  write_file_atomic(report / "videos.sha256", sums);
  doc.paragraph("Copied beside this report: " + list +
                "; videos.sha256 lists the SHA-256 of every stimulus MP4 (sha256sum format, "
                "paths relative to ../set/).");
}

}  // namespace

std::vector<std::string> write_reproduce_report(const fs::path& run,
                                                const ReproduceOptions& options) {
  const Inputs in = read_inputs(run);
  const RunSizes sizes = run_sizes(options.quick);
  const fs::path report = run / "report";
  Document doc;
  doc.title = "Pedestrian Dominance Modeling: reproduction report";
  intro(doc, in, options, sizes);
  doc.link({"timing", "Timing page",
            "— wall-clock times of this run and the identification timing table in the paper's "
            "layout. It is the only part of the report that differs between runs with the same "
            "seed and is left out of byte comparisons; everything else is byte-identical for the "
            "same seed.",
            ""});
  stages_section(doc, run);
  ranges_section(doc, in);
  coefficients_section(doc, in);
  loocv_section(doc, in);
  rater_models_section(doc, in);
  reliability_section(doc, in);
  trajectories_section(doc, in, report);
  exit_section(doc, in, report);
  identify_section(doc, in, report);
  navigation_section(doc, in);
  vehicle_section(doc, in);
  scenario_pages(doc, in, report);
  tables_section(doc, in, report);
  write_report(doc, report, "index");
  fs::rename(report / "index.md", report / "report.md");
  return {"report"};
}

Json comparison_to_json(const ModelComparison& c) {
  Json models = Json::array();
  for (const auto& m : c.models) {
    Json coefficients = Json::array(), thresholds = Json::array(), variances = Json::array();
    for (const auto& k : m.coefficients)
      coefficients.push_back(coefficient_json(k));
    for (const auto& k : m.thresholds)
      thresholds.push_back(coefficient_json(k));
    for (const auto& v : m.variances)
      variances.push_back({{"group", v.group},
                           {"levels", v.levels},
                           {"variance", v.variance},
                           {"sd", v.sd},
                           {"share", v.share}});
    Json row{{"kind", m.kind},
             {"coefficients", coefficients},
             {"thresholds", thresholds},
             {"variances", variances},
             {"loocv_mae", m.loocv_mae},
             {"loocv_rmse", m.loocv_rmse},
             {"interval", m.interval},
             {"evaluations", m.evaluations},
             {"gradient_norm", m.gradient_norm}};
    if (m.implied_slopes) row["implied_slopes"] = *m.implied_slopes;
    models.push_back(row);
  }
  return {{"confidence", c.confidence}, {"videos", c.videos},
          {"raters", c.raters},         {"rater_video_cells", c.rater_video_cells},
          {"answers", c.answers},       {"models", models}};
}

ModelComparison comparison_from_json(const Json& j) {
  ModelComparison c;
  c.confidence = j["confidence"].get<double>();
  c.videos = j["videos"].get<int>();
  c.raters = j["raters"].get<int>();
  c.rater_video_cells = j["rater_video_cells"].get<int>();
  c.answers = j["answers"].get<int>();
  for (const auto& row : j["models"]) {
    ComparedModel m;
    m.kind = row["kind"].get<std::string>();
    for (const auto& k : row["coefficients"])
      m.coefficients.push_back(coefficient_of(k));
    for (const auto& k : row["thresholds"])
      m.thresholds.push_back(coefficient_of(k));
    for (const auto& v : row["variances"])
      m.variances.push_back({v["group"].get<std::string>(), v["levels"].get<int>(),
                             v["variance"].get<double>(), v["sd"].get<double>(),
                             v["share"].get<double>()});
    m.loocv_mae = row["loocv_mae"].get<double>();
    m.loocv_rmse = row["loocv_rmse"].get<double>();
    m.interval = row["interval"].get<std::string>();
    m.evaluations = row["evaluations"].get<int>();
    m.gradient_norm = row["gradient_norm"].get<double>();
    if (row.contains("implied_slopes"))
      m.implied_slopes = row["implied_slopes"].get<std::array<double, 5>>();
    c.models.push_back(std::move(m));
  }
  return c;
}

void write_timing_report(const fs::path& run, const TimingInfo& timing) {
  Document doc;
  doc.title = "pdm reproduce: timing (wall-clock, differs between runs)";
  doc.link({"index", "Back to the report", "", "report"});
  doc.paragraph(
      "Wall-clock times of the last `pdm reproduce` invocation on this machine. "
      "These numbers are not reproducible (machine load, cores) and this page is "
      "excluded from the byte comparison with tests/reproduce/reference/.");
  Table t = make_table({"stage", "this invocation", "wall time (s)"}, 2);
  double total = 0;
  for (const auto& s : timing.stages) {
    t.rows.push_back({s.name, s.reused ? "reused (done earlier)" : (s.skipped ? "skipped" : "ran"),
                      fx(s.wall_s, 1)});
    total += s.wall_s;
  }
  t.rows.push_back({"total", "", fx(total, 1)});
  doc.table(t);
  doc.heading("Identification timing (the paper's table layout)");
  const fs::path csv = run / "identify" / "out" / "timing.csv";
  if (fs::exists(csv)) {
    const CsvTable tab = parse_csv_table(read_file(csv), csv.string());
    Table tt = make_table(tab.header);
    for (const auto& r : tab.rows)
      tt.rows.push_back(r.fields);
    doc.table(tt);
  } else {
    doc.paragraph("No identification run (no ETH data).");
  }
  doc.paragraph(
      "Paper (4-core Xeon E5-1620 v3): 0.022-0.061 s per frame for the motion model and "
      "44-315 µs per frame for dominance over eleven benchmark videos (e.g. Street: 147 "
      "pedestrians, 9014 frames, 0.022 s, 280E-06 s).");
  write_report(doc, run / "report", "timing");
}

}  // namespace pdm::pipeline::reproduce_detail
