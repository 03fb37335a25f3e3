#include "pdm/report/model_comparison.h"

#include <algorithm>
#include <cmath>

#include "pdm/common/motion_parameters.h"
#include "pdm/common/text.h"
#include "pdm/regression/model.h"

namespace pdm::report {

using namespace pdm::regression;

ComparedModel compared_ols(const FitResult& fit, const LoocvResult& cv) {
  ComparedModel m;
  m.kind = "ols";
  m.coefficients = fit.coefficients;
  const double var = fit.sigma * fit.sigma;
  m.variances = {{"residual (labels)", fit.n, var, fit.sigma, 1.0}};
  m.loocv_mae = cv.mae;
  m.loocv_rmse = cv.rmse;
  m.interval = "t, " + format_fixed(fit.df_residual, 0) + " df";
  return m;
}

namespace {

/// What the rater-aware fits share: their coefficients, LOOCV and optimiser figures.
template <typename RaterFit>
ComparedModel compared_rater_model(std::string kind, const RaterFit& fit, const RaterLoocv& cv) {
  ComparedModel m;
  m.kind = std::move(kind);
  m.coefficients = fit.coefficients;
  m.loocv_mae = cv.mae;
  m.loocv_rmse = cv.rmse;
  m.evaluations = fit.evaluations;
  m.gradient_norm = fit.gradient_norm;
  return m;
}

}  // namespace

ComparedModel compared_mixed(const MixedFit& fit, const RaterLoocv& cv) {
  ComparedModel m = compared_rater_model("mixed", fit, cv);
  m.variances = fit.variances;
  m.interval = "t, " + format_fixed(fit.df, 0) + " df (videos - fixed effects)";
  return m;
}

ComparedModel compared_ordinal(const OrdinalFit& fit, const RaterLoocv& cv) {
  ComparedModel m = compared_rater_model("ordinal", fit, cv);
  m.implied_slopes = fit.implied_slopes;
  m.thresholds = fit.thresholds;
  const double logistic_var = M_PI * M_PI / 3.0;
  m.variances = {fit.rater,
                 {"answer (logistic)", fit.observations, logistic_var, std::sqrt(logistic_var),
                  1.0 - fit.rater.share}};
  m.interval = "Wald, normal";
  return m;
}

namespace {

std::string fx(double v, int decimals = 3) {
  return format_fixed(v, decimals);
}

std::string with_interval(const Coefficient& c) {
  return fx(c.estimate) + " [" + fx(c.ci_low) + ", " + fx(c.ci_high) + "]";
}

std::string column_name(const ComparedModel& m) {
  if (m.kind == "ols") return "OLS on labels (paper)";
  if (m.kind == "mixed") return "LMM on per-rater d";
  return "CLMM latent beta (logit)";
}

const Coefficient* find(const ComparedModel& m, const std::string& key) {
  for (const auto& c : m.coefficients)
    if (c.key == key) return &c;
  return nullptr;
}

Table coefficient_table(const ModelComparison& cmp) {
  Table t{{"parameter"}, {}, {}};
  const ComparedModel* ordinal = nullptr;
  for (const auto& m : cmp.models) {
    t.header.push_back(column_name(m));
    if (m.kind == "ordinal") ordinal = &m;
  }
  if (ordinal) t.header.emplace_back("CLMM implied slope (d scale)");
  t.header.emplace_back("paper D");
  std::vector<std::string> keys;
  for (const auto& m : cmp.models)
    for (const auto& c : m.coefficients)
      if (std::find(keys.begin(), keys.end(), c.key) == keys.end()) keys.push_back(c.key);
  std::stable_partition(keys.begin(), keys.end(), [](const auto& k) { return k == "intercept"; });
  const auto paper = paper_model().coefficients.d;
  for (const auto& key : keys) {
    std::vector<std::string> row{key};
    for (const auto& m : cmp.models) {
      const Coefficient* c = find(m, key);
      row.push_back(c ? with_interval(*c) : (m.kind == "ordinal" ? "(thresholds)" : "-"));
    }
    size_t k = kMotionParameterCount;
    for (size_t i = 0; i < kMotionParameterCount; ++i)
      if (kMotionParameters[i].key == key) k = i;
    if (ordinal) row.push_back(k < kMotionParameterCount ? fx((*ordinal->implied_slopes)[k]) : "-");
    row.push_back(k < kMotionParameterCount ? fx(paper[k], 2) : "0 (none)");
    t.rows.push_back(row);
  }
  t.right_align.assign(t.header.size(), true);
  t.right_align[0] = false;
  return t;
}

Table error_table(const ModelComparison& cmp) {
  Table t{{"model", "LOOCV MAE", "LOOCV RMSE", "accuracy 1 - MAE", "intervals",
           "variance components (sd; share)"},
          {},
          {}};
  for (const auto& m : cmp.models) {
    std::string shares;
    for (const auto& v : m.variances)
      shares += (shares.empty() ? "" : "; ") + v.group + " " + fx(v.sd, 4) + " (" +
                fx(100 * v.share, 1) + " %)";
    t.rows.push_back({column_name(m), fx(m.loocv_mae, 4), fx(m.loocv_rmse, 4),
                      fx(100 * (1 - m.loocv_mae), 1) + " %", m.interval, shares});
  }
  t.right_align = {false, true, true, true, false, false};
  return t;
}

}  // namespace

void add_model_comparison(Document& doc, const ModelComparison& cmp, int level) {
  doc.heading("Rater-aware models", level);
  doc.paragraph(
      "The paper averages each video's ratings into one label and fits least squares on " +
      std::to_string(cmp.videos) +
      " points. The rater-aware models use every answer: the linear mixed model (LMM) fits "
      "each rater's own dominance d (the label formula on one rater's four answers; " +
      std::to_string(cmp.rater_video_cells) + " rater-video cells of " +
      std::to_string(cmp.raters) +
      " raters) with random intercepts for raters (leniency) and videos (what the five "
      "parameters do not explain), by REML; the cumulative link mixed model (CLMM) fits the " +
      std::to_string(cmp.answers) +
      " raw answers (1..5, Submissive and Withdrawn reversed) with a logit link, four "
      "thresholds and a random rater effect, by the Laplace approximation. Intervals are " +
      fx(100 * cmp.confidence, 0) +
      " %. The CLMM's coefficients are on its latent logit scale; its implied slope is the "
      "average change of the implied dominance (the label formula's expectation, 0..1) per "
      "normalised unit, the scale of the paper's D. LOOCV leaves one video out (all its "
      "answers) and predicts its label from the fixed effects.");
  doc.table(coefficient_table(cmp));
  doc.table(error_table(cmp));
  for (const auto& m : cmp.models) {
    if (m.kind != "ordinal") continue;
    std::string text = "CLMM thresholds (logit):";
    for (const auto& a : m.thresholds)
      text += " " + a.key + " " + with_interval(a) + ";";
    text += " rater sd " + fx(m.variances.front().sd, 4) +
            ". Shares of the latent variance: rater effect against the logistic answer noise "
            "(variance pi²/3).";
    doc.paragraph(text);
  }
  std::string conv = "Convergence:";
  for (const auto& m : cmp.models)
    if (m.kind != "ols")
      conv += " " + std::string(m.kind == "mixed" ? "LMM" : "CLMM") + " " +
              std::to_string(m.evaluations) + " evaluations, |gradient| " +
              (m.gradient_norm < 1e-3 ? std::string("< 0.001") : fx(m.gradient_norm, 3)) + ";";
  conv.back() = '.';
  if (cmp.models.size() > 1) doc.paragraph(conv);
}

}  // namespace pdm::report
