#include "pdm/report/fit_report.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "pdm/common/motion_parameters.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"

namespace pdm::report {

using namespace pdm::regression;

namespace {

std::string fx(double v, int decimals = 3) {
  return format_fixed(v, decimals);
}
std::string interval(double lo, double hi, int decimals = 3) {
  return "[" + fx(lo, decimals) + ", " + fx(hi, decimals) + "]";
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

void inputs_section(Document& doc, const Dataset& data, const FitReportInputs& in) {
  doc.heading("Inputs and settings");
  Table inputs{{"item", "value"}, {}, {}};
  inputs.rows.push_back({"labels", in.labels_name});
  inputs.rows.push_back({"labels SHA-256", data.sha256});
  inputs.rows.push_back({"videos (n)", std::to_string(data.rows.size())});
  std::map<std::string, int> per_scenario_count;
  for (const auto& r : data.rows)
    ++per_scenario_count[r.scenario];
  std::string counts;
  for (const auto& [sc, n] : per_scenario_count)
    counts += (counts.empty() ? "" : ", ") + sc + " " + std::to_string(n);
  inputs.rows.push_back({"videos per scenario", counts});
  if (in.ratings_name) {
    inputs.rows.push_back({"ratings", *in.ratings_name});
    inputs.rows.push_back({"ratings SHA-256", in.ratings_sha256});
    inputs.rows.push_back({"ratings (rows / participants)", std::to_string(in.rating_rows) + " / " +
                                                                std::to_string(in.participants)});
  }
  inputs.rows.push_back({"form", std::string(form_name(in.options.form)) +
                                     (in.options.form == FitForm::no_intercept
                                          ? " (the paper's: d = D . x)"
                                          : (in.options.form == FitForm::intercept
                                                 ? " (d = b0 + D . x)"
                                                 : " (d = D . x, penalty lambda |D|^2)"))});
  if (in.options.form == FitForm::ridge)
    inputs.rows.push_back({"lambda", format_double(in.options.lambda)});
  inputs.rows.push_back({"bootstrap", in.bootstrap_replicates > 0
                                          ? std::to_string(in.bootstrap_replicates) +
                                                " replicates, seed " + std::to_string(in.seed)
                                          : "off"});
  inputs.rows.push_back({"tool", "pdm " + std::string(version())});
  doc.table(inputs);
}

void coefficients_section(Document& doc, const FitReportInputs& in, const FitResults& res) {
  doc.heading("Coefficients");
  const std::string level = fx(100 * in.options.confidence, 0) + " %";
  Table coef{{"parameter", "estimate", "SE", "t", "CI (t, " + level + ")"}, {}, {}};
  if (res.bootstrap_videos) coef.header.push_back("CI (bootstrap videos)");
  if (res.bootstrap_raters) coef.header.push_back("CI (bootstrap raters)");
  coef.header.push_back("paper D");
  const auto paper = paper_model().coefficients.d;
  for (size_t j = 0; j < res.fit.coefficients.size(); ++j) {
    const auto& c = res.fit.coefficients[j];
    std::vector<std::string> row{c.key, fx(c.estimate, 4), fx(c.std_error, 4), fx(c.t_value, 2),
                                 interval(c.ci_low, c.ci_high, 4)};
    if (res.bootstrap_videos)
      row.push_back(interval(res.bootstrap_videos->ci_low[j], res.bootstrap_videos->ci_high[j], 4));
    if (res.bootstrap_raters)
      row.push_back(interval(res.bootstrap_raters->ci_low[j], res.bootstrap_raters->ci_high[j], 4));
    const size_t k = j - (res.fit.coefficients.size() - 5);
    row.push_back(c.key == "intercept" ? "0 (none)" : fx(paper[k], 2));
    coef.rows.push_back(row);
  }
  coef.right_align.assign(coef.header.size(), true);
  coef.right_align[0] = false;
  doc.table(coef);
  std::string stats_text =
      "R² (uncentred, 1 - RSS / sum d², the definition that matches a model without "
      "intercept) = " +
      fx(res.fit.r2_uncentred) +
      "; centred R² (1 - RSS / sum (d - mean d)², "
      "the usual one, comparable across forms) = " +
      fx(res.fit.r2_centred) + ". Residual sd sigma = " + fx(res.fit.sigma, 4) + " on " +
      fx(res.fit.df_residual, 2) + " residual degrees of freedom; RSS = " + fx(res.fit.rss, 4) +
      ".";
  if (in.options.form == FitForm::ridge)
    stats_text +=
        " Ridge: the SEs are the sandwich sigma² (X'X+lambda I)^-1 X'X (X'X+lambda "
        "I)^-1, conditional on lambda, and the estimates are biased towards 0, so the "
        "t intervals are approximate; degrees of freedom use trace(H).";
  doc.paragraph(stats_text);
  if (res.bootstrap_videos)
    doc.paragraph("Bootstrap intervals are percentile intervals. Videos: " +
                  std::to_string(res.bootstrap_videos->used) + " of " +
                  std::to_string(res.bootstrap_videos->replicates) +
                  " replicates resampled the videos with replacement and could be fitted." +
                  (res.bootstrap_raters
                       ? " Raters: " + std::to_string(res.bootstrap_raters->used) + " of " +
                             std::to_string(res.bootstrap_raters->replicates) +
                             " replicates resampled participants with replacement, recomputed "
                             "every label with the paper's formula and refitted with the "
                             "parameters fixed; this interval reflects rater sampling only."
                       : std::string(" (No ratings file: no rater bootstrap.)")));
  doc.figure(coefficient_figure(res.fit));
}

void loocv_section(Document& doc, const Dataset& data, const FitResults& res) {
  doc.heading("Leave-one-out cross-validation");
  doc.paragraph(
      "Each video's label is predicted by the model fitted to the other " +
      std::to_string(data.rows.size() - 1) + " videos (actual refits). LOOCV MAE = " +
      fx(res.loocv.mae, 4) + ", RMSE = " + fx(res.loocv.rmse, 4) +
      "; accuracy as the paper defines it, 1 - MAE = " + fx(100 * (1 - res.loocv.mae), 1) +
      " % (paper: MAE 0.15, ~85 %). The closed-form hat-matrix shortcut d_i - e_i / (1 - "
      "h_ii) agrees with the refits to " +
      format_double(res.loocv.max_shortcut_difference) + " (largest difference).");
  doc.figure(dominance_values_figure(data, res.loocv));
  doc.figure(observed_figure(data, res.loocv));
  doc.figure(residual_figure(res.fit));
}

void error_split_section(Document& doc, const FitResults& res) {
  if (!(res.rater_variance && res.residual_variance)) return;
  doc.heading("Where the error comes from");
  const double rater = *res.rater_variance, resid = *res.residual_variance;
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

void per_scenario_section(Document& doc, const FitResults& res) {
  if (res.per_scenario.empty()) return;
  doc.heading("Per-scenario fits");
  Table t{{"scenario", "n"}, {}, {}};
  for (const auto& info : kMotionParameters)
    t.header.emplace_back(info.key);
  t.header.emplace_back("R² (uncentred)");
  for (const auto& sc : res.per_scenario) {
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

void per_video_section(Document& doc, const Dataset& data, const FitReportInputs& in,
                       const FitResults& res) {
  doc.heading("Per video");
  Table pv{{"video", "scenario", "d", "fitted", "LOOCV prediction", "|error|", "leverage"}, {}, {}};
  for (size_t i = 0; i < data.rows.size(); ++i) {
    const auto& r = data.rows[i];
    pv.rows.push_back({r.video, r.scenario, fx(r.d), fx(res.fit.fitted[i]),
                       fx(res.loocv.predicted[i]), fx(res.loocv.abs_error[i]),
                       fx(res.fit.leverage[i])});
  }
  pv.right_align = {false, false, true, true, true, true, true};
  doc.table(pv);
  doc.paragraph(in.model == ModelKind::ols
                    ? std::string("Machine-readable: model.json (format pdmkit-pdm-model, "
                                  "version 1) and loocv.csv.")
                    : "Machine-readable: model.json (format pdmkit-pdm-model, version 1, form " +
                          in.model_form +
                          ": the model of the section Rater-aware models) and loocv.csv "
                          "(the OLS fit's).");
}

}  // namespace

Document fit_report_document(const Dataset& data, const FitReportInputs& in,
                             const FitResults& res) {
  Document doc;
  doc.title = "Pedestrian Dominance Model fit";
  inputs_section(doc, data, in);
  coefficients_section(doc, in, res);
  loocv_section(doc, data, res);
  error_split_section(doc, res);
  if (res.comparison) add_model_comparison(doc, *res.comparison);
  per_scenario_section(doc, res);
  per_video_section(doc, data, in, res);
  return doc;
}

}  // namespace pdm::report
