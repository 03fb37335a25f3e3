// Agreement of the rater-aware models with R, the field's reference (Debian's r-cran-lme4 and
// r-cran-ordinal): fixed effects and variance components of the LMM within 1e-4 of
// lme4::lmer(REML = TRUE), CLMM coefficients and thresholds within 1e-3 of ordinal::clmm
// (Laplace), on the study of `pdm reproduce --quick` and on a freshly drawn full-size study.
// A missing Rscript or R package fails these tests.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "pdm/common/csv.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/regression/mixed.h"
#include "pdm/regression/ordinal.h"
#include "rater_study.h"
#include "testing.h"

namespace pdm::regression {
namespace {

std::map<std::string, double> run_r(const RaterData& data, const std::string& which) {
  const auto dir = pdm::testing::temp_dir();
  testing::write_cells_csv(data, dir / "cells.csv");
  const auto script =
      pdm::testing::source_dir() / "tests" / "regression" / "rater_models_reference.R";
  const auto r =
      pdm::testing::run_shell("Rscript '" + script.string() + "' '" + (dir / "cells.csv").string() +
                              "' '" + (dir / "r.csv").string() + "' " + which);
  EXPECT_EQ(r.rc, 0) << "Rscript (r-base-core, r-cran-lme4, r-cran-ordinal) failed:\n" << r.out;
  std::map<std::string, double> out;
  if (r.rc != 0) return out;
  const CsvTable t = parse_csv_table(read_file(dir / "r.csv"), "r.csv");
  for (const auto& row : t.rows)
    out[row.fields.at(0)] = *parse_double(row.fields.at(1));
  return out;
}

void expect_lmm_agrees(const RaterData& data) {
  const auto r = run_r(data, "lmm");
  ASSERT_FALSE(r.empty());
  const MixedFit f = fit_mixed(data, {});
  for (size_t k = 0; k < 5; ++k) {
    EXPECT_NEAR(f.coefficients[k].estimate, r.at("lmm_beta" + std::to_string(k + 1)), 1e-4);
    EXPECT_NEAR(f.coefficients[k].std_error, r.at("lmm_se" + std::to_string(k + 1)), 1e-4);
  }
  EXPECT_NEAR(f.variances[0].variance, r.at("lmm_var_rater"), 1e-4);
  EXPECT_NEAR(f.variances[1].variance, r.at("lmm_var_video"), 1e-4);
  EXPECT_NEAR(f.variances[2].variance, r.at("lmm_var_residual"), 1e-4);
  EXPECT_NEAR(f.reml_criterion, r.at("lmm_reml"), 1e-4 * std::fabs(r.at("lmm_reml")));
  std::printf("lmm: REML %.6f (R %.6f), var rater %.6g video %.6g residual %.6g, %d evaluations\n",
              f.reml_criterion, r.at("lmm_reml"), f.variances[0].variance, f.variances[1].variance,
              f.variances[2].variance, f.evaluations);
}

void expect_clmm_agrees(const RaterData& data) {
  const auto r = run_r(data, "clmm");
  ASSERT_FALSE(r.empty());
  const OrdinalFit f = fit_ordinal(data, {});
  for (size_t k = 0; k < 5; ++k)
    EXPECT_NEAR(f.coefficients[k].estimate, r.at("clmm_beta" + std::to_string(k + 1)), 1e-3);
  for (size_t k = 0; k < 4; ++k)
    EXPECT_NEAR(f.thresholds[k].estimate, r.at("clmm_alpha" + std::to_string(k + 1)), 1e-3);
  EXPECT_NEAR(f.rater.sd, r.at("clmm_rater_sd"), 1e-3);
  EXPECT_NEAR(f.log_likelihood, r.at("clmm_loglik"), 1e-3);
  std::printf("clmm: logLik %.6f (R %.6f), rater sd %.6f (R %.6f), %d evaluations\n",
              f.log_likelihood, r.at("clmm_loglik"), f.rater.sd, r.at("clmm_rater_sd"),
              f.evaluations);
}

TEST(RaterModelsR, QuickRunStudyIsTheCommittedOne) {
  // The regenerated ratings give the committed quick run's labels.
  const RaterData data = testing::quick_run_study();
  const CsvTable labels =
      parse_csv_table(read_file(pdm::testing::source_dir() / "tests" / "reproduce" / "reference" /
                                "tables" / "labels.csv"),
                      "labels.csv");
  ASSERT_EQ(labels.rows.size(), data.videos.rows.size());
  const size_t c_d = *labels.column("d");
  for (size_t i = 0; i < labels.rows.size(); ++i) {
    EXPECT_EQ(labels.rows[i].fields[0], data.videos.rows[i].video);
    EXPECT_NEAR(*parse_double(labels.rows[i].fields[c_d]), data.videos.rows[i].d, 1e-12);
  }
}

TEST(RaterModelsR, MixedModelMatchesLme4OnQuickRunStudy) {
  expect_lmm_agrees(testing::quick_run_study());
}

TEST(RaterModelsR, MixedModelMatchesLme4OnFullSizeStudy) {
  expect_lmm_agrees(testing::synthetic_study(12, 390, 6, paper_model(), RaterModel{}, 7));
}

TEST(RaterModelsR, OrdinalModelMatchesClmmOnQuickRunStudy) {
  expect_clmm_agrees(testing::quick_run_study());
}

TEST(RaterModelsR, OrdinalModelMatchesClmmOnFullSizeStudy) {
  expect_clmm_agrees(testing::synthetic_study(12, 390, 6, paper_model(), RaterModel{}, 7));
}

}  // namespace
}  // namespace pdm::regression
