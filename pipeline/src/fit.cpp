#include "pdm/pipeline/fit.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/progress.h"
#include "pdm/common/sha256.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"
#include "pdm/report/report.h"

namespace pdm::pipeline {

using namespace pdm::report;  // figures and documents

using namespace pdm::regression;

namespace {

std::string fx(double v, int decimals = 3) {
  return format_fixed(v, decimals);
}
std::string interval(double lo, double hi, int decimals = 3) {
  return "[" + fx(lo, decimals) + ", " + fx(hi, decimals) + "]";
}

/// Variance of a label from rater sampling: var over raters of the per-rater d / n raters.
std::optional<double> mean_label_noise_variance(const Dataset& data,
                                                std::span<const Rating> ratings) {
  std::map<std::pair<std::string, std::string>, std::array<int, 4>> per_rater;
  std::map<std::pair<std::string, std::string>, std::array<int, 4>> seen;
  for (const auto& r : ratings) {
    auto& v = per_rater[{r.video, r.participant}];
    v[static_cast<size_t>(r.item)] = r.value;
    seen[{r.video, r.participant}][static_cast<size_t>(r.item)] = 1;
  }
  std::map<std::string, std::vector<double>> by_video;
  for (const auto& [key, items] : per_rater) {
    const auto& s = seen[key];
    if (s[0] && s[1] && s[2] && s[3])
      by_video[key.first].push_back(dominance_label(items[0], items[1], items[2], items[3]));
  }
  double total = 0;
  int videos = 0;
  for (const auto& row : data.rows) {
    auto it = by_video.find(row.video);
    if (it == by_video.end() || it->second.size() < 2) continue;
    const auto& v = it->second;
    double mean = 0, ss = 0;
    for (double d : v)
      mean += d;
    mean /= static_cast<double>(v.size());
    for (double d : v)
      ss += (d - mean) * (d - mean);
    total += ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size());
    ++videos;
  }
  if (videos == 0) return std::nullopt;
  return total / videos;
}

std::string loocv_csv(const Dataset& data, const FitResult& f, const LoocvResult& cv) {
  std::string out = "# pdmkit loocv format_version=1 tool=pdm " + std::string(version()) +
                    "\n"
                    "video,scenario,d,fitted,loocv_predicted,loocv_abs_error,leverage\n";
  for (size_t i = 0; i < data.rows.size(); ++i) {
    const auto& r = data.rows[i];
    out += csv_escape(r.video) + "," + csv_escape(r.scenario) + "," + format_double(r.d) + "," +
           format_double(f.fitted[i]) + "," + format_double(cv.predicted[i]) + "," +
           format_double(cv.abs_error[i]) + "," + format_double(f.leverage[i]) + "\n";
  }
  return out;
}

Figure dominance_values_figure(const Dataset& data, const LoocvResult& cv) {
  Chart c;
  c.x_label = "question video";
  c.y_label = "dominance d (0..1)";
  Series user{"user-obtained d (study labels)", SeriesKind::bars, {}, {}, {}, {}, {}};
  Series pdm{"PDM prediction (LOOCV, video held out)", SeriesKind::bars, {}, {}, {}, {}, {}};
  for (size_t i = 0; i < data.rows.size(); ++i) {
    c.x_categories.push_back(data.rows[i].video);
    user.x.push_back(static_cast<double>(i));
    user.y.push_back(data.rows[i].d);
    pdm.x.push_back(static_cast<double>(i));
    pdm.y.push_back(cv.predicted[i]);
  }
  c.series = {user, pdm};
  c.width_px = std::max(900, 22 * static_cast<int>(data.rows.size()) + 120);
  double lo = 0, hi = 1;
  for (double v : cv.predicted)
    lo = std::min(lo, v), hi = std::max(hi, v);
  c.y_min = std::floor(lo * 10) / 10;
  c.y_max = std::ceil(hi * 10) / 10 + 0.1;
  return {"dominance_values",
          "Dominance Values: the label d of each question video from the perception study "
          "(blue) beside the PDM's leave-one-out prediction for that video (orange), i.e. the "
          "prediction of the model fitted to the other " +
              std::to_string(data.rows.size() - 1) +
              " videos. Vertical axis: dominance on the label's 0..1 scale (predictions are not "
              "clamped). LOOCV MAE = " +
              fx(cv.mae) + ".",
          c};
}

Figure residual_figure(const FitResult& f) {
  Chart c;
  c.x_label = "fitted dominance d-hat (0..1 scale)";
  c.y_label = "residual d - d-hat (dominance units)";
  Series s{"residual of the full fit", SeriesKind::points, f.fitted, f.residuals, {}, {}, {}};
  c.series = {s};
  c.reference_lines = {{0, 0, "zero"}};
  c.legend = false;
  return {"residuals",
          "Residuals of the full fit against the fitted values, one point per video (both axes "
          "in dominance units). The dashed line is zero; a funnel or a curve here would mean the "
          "linear form misses structure. Residual sd (sigma) = " +
              fx(f.sigma) + ".",
          c};
}

Figure observed_figure(const Dataset& data, const LoocvResult& cv) {
  Chart c;
  c.x_label = "PDM prediction, LOOCV (dominance, 0..1 scale)";
  c.y_label = "user-obtained d (0..1)";
  Series s{"video", SeriesKind::points, cv.predicted, {}, {}, {}, {}};
  for (const auto& r : data.rows)
    s.y.push_back(r.d);
  c.series = {s};
  c.reference_lines = {{1, 0, "y = x"}};
  c.legend = false;
  c.x_min = -0.25, c.x_max = 1.25, c.y_min = -0.05, c.y_max = 1.05;
  return {"observed_vs_loocv",
          "User-obtained label against the leave-one-out prediction for every video; the dashed "
          "line is perfect agreement (y = x). Horizontal distance to the line is the LOOCV error.",
          c};
}

Figure coefficient_figure(const FitResult& f) {
  const auto paper = paper_model().coefficients.d;
  Chart c;
  c.x_label = "motion parameter (normalised by half range)";
  c.y_label = "coefficient (dominance per normalised unit)";
  Series fitted{"this fit (with " + fx(100 * f.confidence, 0) + " % t interval)",
                SeriesKind::bars,
                {},
                {},
                {},
                {},
                {}};
  Series published{
      "paper: D = (0.01, -0.07, -0.41, 0.05, 0.14)", SeriesKind::bars, {}, {}, {}, {}, {}};
  const size_t offset = f.coefficients.size() - 5;
  for (size_t k = 0; k < 5; ++k) {
    const auto& coef = f.coefficients[offset + k];
    c.x_categories.emplace_back(kMotionParameters[k].key);
    fitted.x.push_back(static_cast<double>(k));
    fitted.y.push_back(coef.estimate);
    fitted.y_low.push_back(coef.ci_low);
    fitted.y_high.push_back(coef.ci_high);
    published.x.push_back(static_cast<double>(k));
    published.y.push_back(paper[k]);
  }
  c.series = {fitted, published};
  c.reference_lines = {{0, 0, ""}};
  return {"coefficients",
          "Fitted coefficients D (blue, with t-based confidence intervals) beside the paper's "
          "published D (orange). Each coefficient is the change in dominance per half range of "
          "its parameter (x_k = (P_k - default_k) / half_range_k).",
          c};
}

/// Fits the rater-aware models the job asks for and fills the comparison.
void fit_rater_models(const FitJob& job, const Dataset& data, std::span<const Rating> ratings,
                      FitSummary& s) {
  const bool want_mixed = job.compare_models || job.model == ModelKind::mixed;
  const bool want_ordinal = job.compare_models || job.model == ModelKind::ordinal;
  if (!want_mixed && !want_ordinal) return;
  if (!job.ratings_path)
    throw InputError("", 0, "--model",
                     "the mixed and ordinal models fit the individual answers: give --ratings "
                     "FILE or --db study.db");
  const RaterData rd = join_ratings(data, ratings);
  ModelComparison cmp;
  cmp.confidence = job.options.confidence;
  cmp.videos = static_cast<int>(data.rows.size());
  cmp.raters = static_cast<int>(rd.raters.size());
  cmp.rater_video_cells = static_cast<int>(rd.cells.size());
  cmp.answers = 4 * cmp.rater_video_cells;
  cmp.models.push_back(compared_ols(s.fit, s.loocv));
  Progress progress("rater-aware models", (want_mixed ? 1 : 0) + (want_ordinal ? 1 : 0));
  const bool intercept = job.options.form == FitForm::intercept;
  if (want_mixed) {
    const MixedOptions o{intercept, job.options.confidence};
    s.mixed = fit_mixed(rd, o);
    s.mixed_loocv = leave_one_video_out_mixed(rd, o);
    cmp.models.push_back(compared_mixed(*s.mixed, *s.mixed_loocv));
    progress.advance();
  }
  if (want_ordinal) {
    const OrdinalOptions o{job.options.confidence};
    s.ordinal = fit_ordinal(rd, o);
    s.ordinal_loocv = leave_one_video_out_ordinal(rd, o);
    cmp.models.push_back(compared_ordinal(*s.ordinal, *s.ordinal_loocv));
    progress.advance();
  }
  s.comparison = std::move(cmp);
}

Model written_model(const FitJob& job, const FitSummary& s, const Dataset& data,
                    std::span<const Rating> ratings, std::span<const ScenarioFit> scenarios) {
  if (job.model == ModelKind::mixed)
    return model_from_mixed(*s.mixed, join_ratings(data, ratings), &*s.mixed_loocv);
  if (job.model == ModelKind::ordinal)
    return model_from_ordinal(*s.ordinal, join_ratings(data, ratings), &*s.ordinal_loocv);
  return model_from_fit(s.fit, data, &s.loocv, scenarios);
}

void validate_model_choice(const FitJob& job) {
  if (job.model == ModelKind::ols) return;
  if (job.options.form == FitForm::ridge)
    throw InputError("", 0, "--form",
                     "ridge is an OLS form; the mixed and ordinal models take "
                     "no_intercept (or intercept for mixed)");
  if (job.model == ModelKind::ordinal && job.options.form == FitForm::intercept)
    throw InputError("", 0, "--form",
                     "the ordinal model has no intercept: its thresholds carry the level");
  if (job.per_scenario)
    throw InputError("", 0, "--per-scenario", "per-scenario fits are OLS fits (--model ols)");
}

}  // namespace

FitSummary run_fit(const FitJob& job) {
  validate_model_choice(job);
  if (job.bootstrap_replicates < 0 || job.bootstrap_replicates == 1)
    throw InputError("--bootstrap: expected 0 (off) or at least 2 replicates");
  const Dataset data = read_labels_csv(job.labels_path);
  std::vector<Rating> ratings;
  std::string ratings_sha;
  if (job.ratings_path) {
    const std::string text = read_file(*job.ratings_path);
    ratings = parse_ratings_csv(text, *job.ratings_path);
    ratings_sha = sha256_hex(text);
  }
  ensure_writable_directory(job.out_dir);

  FitSummary s;
  s.fit = fit(data, job.options);
  s.loocv = leave_one_out(data, job.options);
  const BootstrapOptions boot{job.bootstrap_replicates, job.seed, job.options.confidence};
  if (job.bootstrap_replicates > 0) {
    Progress progress("bootstrap", job.ratings_path ? 2 : 1);
    s.bootstrap_videos = bootstrap_videos(data, job.options, boot);
    progress.advance();
    if (job.ratings_path) {
      s.bootstrap_raters = bootstrap_raters(data, ratings, job.options, boot);
      progress.advance();
    }
  }
  std::vector<ScenarioFit> scenarios;
  if (job.per_scenario) scenarios = fit_per_scenario(data, job.options);
  if (job.ratings_path) {
    s.rater_variance = mean_label_noise_variance(data, ratings);
    s.residual_variance = s.fit.sigma * s.fit.sigma;
  }
  fit_rater_models(job, data, ratings, s);

  Model model = written_model(job, s, data, ratings, scenarios);
  model.name = "fit of " + std::filesystem::path(job.labels_path).filename().string();
  const auto model_path = job.out_dir / "model.json";
  write_file_atomic(model_path, model_to_json(model));
  const auto loocv_path = job.out_dir / "loocv.csv";
  write_file_atomic(loocv_path, loocv_csv(data, s.fit, s.loocv));

  Document doc;
  doc.title = "Pedestrian Dominance Model fit";
  doc.heading("Inputs and settings");
  Table inputs{{"item", "value"}, {}, {}};
  inputs.rows.push_back({"labels", std::filesystem::path(job.labels_path).filename().string()});
  inputs.rows.push_back({"labels SHA-256", data.sha256});
  inputs.rows.push_back({"videos (n)", std::to_string(data.rows.size())});
  std::map<std::string, int> per_scenario_count;
  for (const auto& r : data.rows)
    ++per_scenario_count[r.scenario];
  std::string counts;
  for (const auto& [sc, n] : per_scenario_count)
    counts += (counts.empty() ? "" : ", ") + sc + " " + std::to_string(n);
  inputs.rows.push_back({"videos per scenario", counts});
  if (job.ratings_path) {
    std::map<std::string, int> participants;
    for (const auto& r : ratings)
      ++participants[r.participant];
    inputs.rows.push_back(
        {"ratings", std::filesystem::path(*job.ratings_path).filename().string()});
    inputs.rows.push_back({"ratings SHA-256", ratings_sha});
    inputs.rows.push_back(
        {"ratings (rows / participants)",
         std::to_string(ratings.size()) + " / " + std::to_string(participants.size())});
  }
  inputs.rows.push_back({"form", std::string(form_name(job.options.form)) +
                                     (job.options.form == FitForm::no_intercept
                                          ? " (the paper's: d = D . x)"
                                          : (job.options.form == FitForm::intercept
                                                 ? " (d = b0 + D . x)"
                                                 : " (d = D . x, penalty lambda |D|^2)"))});
  if (job.options.form == FitForm::ridge)
    inputs.rows.push_back({"lambda", format_double(job.options.lambda)});
  inputs.rows.push_back({"bootstrap", job.bootstrap_replicates > 0
                                          ? std::to_string(job.bootstrap_replicates) +
                                                " replicates, seed " + std::to_string(job.seed)
                                          : "off"});
  inputs.rows.push_back({"tool", "pdm " + std::string(version())});
  doc.table(inputs);

  doc.heading("Coefficients");
  const std::string level = fx(100 * job.options.confidence, 0) + " %";
  Table coef{{"parameter", "estimate", "SE", "t", "CI (t, " + level + ")"}, {}, {}};
  if (s.bootstrap_videos) coef.header.push_back("CI (bootstrap videos)");
  if (s.bootstrap_raters) coef.header.push_back("CI (bootstrap raters)");
  coef.header.push_back("paper D");
  const auto paper = paper_model().coefficients.d;
  for (size_t j = 0; j < s.fit.coefficients.size(); ++j) {
    const auto& c = s.fit.coefficients[j];
    std::vector<std::string> row{c.key, fx(c.estimate, 4), fx(c.std_error, 4), fx(c.t_value, 2),
                                 interval(c.ci_low, c.ci_high, 4)};
    if (s.bootstrap_videos)
      row.push_back(interval(s.bootstrap_videos->ci_low[j], s.bootstrap_videos->ci_high[j], 4));
    if (s.bootstrap_raters)
      row.push_back(interval(s.bootstrap_raters->ci_low[j], s.bootstrap_raters->ci_high[j], 4));
    const size_t k = j - (s.fit.coefficients.size() - 5);
    row.push_back(c.key == "intercept" ? "0 (none)" : fx(paper[k], 2));
    coef.rows.push_back(row);
  }
  coef.right_align.assign(coef.header.size(), true);
  coef.right_align[0] = false;
  doc.table(coef);
  std::string stats_text =
      "R² (uncentred, 1 - RSS / sum d², the definition that matches a model without "
      "intercept) = " +
      fx(s.fit.r2_uncentred) +
      "; centred R² (1 - RSS / sum (d - mean d)², "
      "the usual one, comparable across forms) = " +
      fx(s.fit.r2_centred) + ". Residual sd sigma = " + fx(s.fit.sigma, 4) + " on " +
      fx(s.fit.df_residual, 2) + " residual degrees of freedom; RSS = " + fx(s.fit.rss, 4) + ".";
  if (job.options.form == FitForm::ridge)
    stats_text +=
        " Ridge: the SEs are the sandwich sigma² (X'X+lambda I)^-1 X'X (X'X+lambda "
        "I)^-1, conditional on lambda, and the estimates are biased towards 0, so the "
        "t intervals are approximate; degrees of freedom use trace(H).";
  doc.paragraph(stats_text);
  if (s.bootstrap_videos)
    doc.paragraph("Bootstrap intervals are percentile intervals. Videos: " +
                  std::to_string(s.bootstrap_videos->used) + " of " +
                  std::to_string(s.bootstrap_videos->replicates) +
                  " replicates resampled the videos with replacement and could be fitted." +
                  (s.bootstrap_raters
                       ? " Raters: " + std::to_string(s.bootstrap_raters->used) + " of " +
                             std::to_string(s.bootstrap_raters->replicates) +
                             " replicates resampled participants with replacement, recomputed "
                             "every label with the paper's formula and refitted with the "
                             "parameters fixed; this interval reflects rater sampling only."
                       : std::string(" (No ratings file: no rater bootstrap.)")));
  doc.figure(coefficient_figure(s.fit));

  doc.heading("Leave-one-out cross-validation");
  doc.paragraph("Each video's label is predicted by the model fitted to the other " +
                std::to_string(data.rows.size() - 1) + " videos (actual refits). LOOCV MAE = " +
                fx(s.loocv.mae, 4) + ", RMSE = " + fx(s.loocv.rmse, 4) +
                "; accuracy as the paper defines it, 1 - MAE = " + fx(100 * (1 - s.loocv.mae), 1) +
                " % (paper: MAE 0.15, ~85 %). The closed-form hat-matrix shortcut d_i - e_i / (1 - "
                "h_ii) agrees with the refits to " +
                format_double(s.loocv.max_shortcut_difference) + " (largest difference).");
  doc.figure(dominance_values_figure(data, s.loocv));
  doc.figure(observed_figure(data, s.loocv));
  doc.figure(residual_figure(s.fit));

  if (s.rater_variance && s.residual_variance) {
    doc.heading("Where the error comes from");
    const double rater = *s.rater_variance, resid = *s.residual_variance;
    const double video = std::max(0.0, resid - rater);
    doc.paragraph(
        "Variance components of the residual: the label of a video is a mean over its raters, "
        "so part of every residual is rater sampling noise, estimated per video as the variance "
        "of the per-rater d over raters divided by the number of raters. Averaged over videos it "
        "is " +
        fx(rater, 5) + " (sd " + fx(std::sqrt(rater), 4) +
        "), against the residual "
        "variance sigma² = " +
        fx(resid, 5) + " (sd " + fx(std::sqrt(resid), 4) + "). So about " +
        fx(100 * std::min(1.0, rater / resid), 0) +
        " % of the residual variance is rater noise "
        "and the remaining " +
        fx(video, 5) + " (sd " + fx(std::sqrt(video), 4) + ", " + fx(100 * video / resid, 0) +
        " %) is video-level variation the five parameters do not "
        "explain (scenario, crowd, what the viewers saw beyond the parameters).");
  }

  if (s.comparison) add_model_comparison(doc, *s.comparison);

  if (!scenarios.empty()) {
    doc.heading("Per-scenario fits");
    Table t{{"scenario", "n"}, {}, {}};
    for (const auto& info : kMotionParameters)
      t.header.emplace_back(info.key);
    t.header.emplace_back("R² (uncentred)");
    for (const auto& sc : scenarios) {
      std::vector<std::string> row{sc.scenario, std::to_string(sc.fit.n)};
      for (double d : sc.fit.motion_coefficients())
        row.push_back(fx(d, 3));
      row.push_back(fx(sc.fit.r2_uncentred));
      t.rows.push_back(row);
    }
    t.right_align.assign(t.header.size(), true);
    t.right_align[0] = false;
    doc.table(t);
    doc.paragraph(
        "Each scenario is fitted on its own videos only (an explicit option); with 12 "
        "videos and 5 coefficients these estimates are much less certain than the "
        "pooled fit. model.json stores them under per_scenario.");
  }

  doc.heading("Per video");
  Table pv{{"video", "scenario", "d", "fitted", "LOOCV prediction", "|error|", "leverage"}, {}, {}};
  for (size_t i = 0; i < data.rows.size(); ++i) {
    const auto& r = data.rows[i];
    pv.rows.push_back({r.video, r.scenario, fx(r.d), fx(s.fit.fitted[i]), fx(s.loocv.predicted[i]),
                       fx(s.loocv.abs_error[i]), fx(s.fit.leverage[i])});
  }
  pv.right_align = {false, false, true, true, true, true, true};
  doc.table(pv);
  doc.paragraph(job.model == ModelKind::ols
                    ? std::string("Machine-readable: model.json (format pdmkit-pdm-model, "
                                  "version 1) and loocv.csv.")
                    : "Machine-readable: model.json (format pdmkit-pdm-model, version 1, form " +
                          model_form_text(model) +
                          ": the model of the section Rater-aware models) and loocv.csv "
                          "(the OLS fit's).");

  s.written = {model_path, loocv_path};
  const auto report_files = write_report(doc, job.out_dir);
  s.written.insert(s.written.end(), report_files.begin(), report_files.end());
  return s;
}

}  // namespace pdm::pipeline
