// `pdm fit`'s library function end to end on a synthetic study: outputs, byte-identical reruns,
// and clear errors on bad input files.
#include "pdm/pipeline/fit.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "pdm/common/text.h"
#include "pdm/regression/model.h"
#include "pdm/regression/panel.h"
#include "testing.h"

namespace pdm::pipeline {
namespace {

using namespace pdm::regression;

struct Study {
  std::filesystem::path labels, ratings;
};

/// Labels and ratings files of a synthetic 48-video study, in docs/formats.md's columns.
Study write_study(const std::filesystem::path& dir, std::uint64_t seed) {
  const auto videos = uniform_design(12, seed);
  const auto panel =
      simulate_panel(videos, balanced_plan(videos, 390, 6, seed), paper_model(), {}, seed);
  const auto ratings = panel_ratings(panel);
  const auto means = item_means(ratings);
  std::string labels =
      "video,scenario,n_raters,mean_submissive,mean_withdrawn,mean_dominant,mean_confident,d,"
      "d_ci_low,d_ci_high,neighbor_dist,max_neighbors,planning_horizon,radius,pref_speed\n";
  for (const auto& v : videos) {
    const auto& m = means.at(v.id);
    labels += v.id + "," + v.scenario + "," + std::to_string(m.count[0]);
    for (double x : m.mean) {
      labels += ",";
      labels += format_double(x);
    }
    labels += ",";
    labels += format_double(m.d());
    labels += ",,";
    for (double p : v.parameters) {
      labels += ",";
      labels += format_double(p);
    }
    labels += "\n";
  }
  std::string long_form = "participant,video,item,value\n";
  for (const auto& r : ratings)
    long_form += r.participant + "," + r.video + "," +
                 std::string(kItemKeys[static_cast<size_t>(r.item)]) + "," +
                 std::to_string(r.value) + "\n";
  Study s{dir / "labels.csv", dir / "ratings.csv"};
  write_file_atomic(s.labels, labels);
  write_file_atomic(s.ratings, long_form);
  return s;
}

FitJob job_for(const Study& s, const std::filesystem::path& out) {
  FitJob job;
  job.labels_path = s.labels.string();
  job.ratings_path = s.ratings.string();
  job.bootstrap_replicates = 200;
  job.seed = 5;
  job.per_scenario = true;
  job.out_dir = out;
  return job;
}

TEST(FitReport, WritesModelReportAndFiguresByteIdenticallyOnRerun) {
  const auto dir = pdm::testing::temp_dir();
  const Study study = write_study(dir, 21);
  const auto a = run_fit(job_for(study, dir / "a"));
  const auto b = run_fit(job_for(study, dir / "b"));
  ASSERT_EQ(a.written.size(), b.written.size());
  ASSERT_GE(a.written.size(), 2u + 2u + 8u);  // model, loocv, md, html, 4 figures x png+svg
  for (size_t i = 0; i < a.written.size(); ++i) {
    EXPECT_EQ(std::filesystem::relative(a.written[i], dir / "a"),
              std::filesystem::relative(b.written[i], dir / "b"));
    EXPECT_EQ(read_file(a.written[i]), read_file(b.written[i])) << a.written[i];
  }
  const Model m = load_model((dir / "a" / "model.json").string());
  EXPECT_EQ(m.n, 48);
  EXPECT_EQ(m.per_scenario.size(), 4u);
  EXPECT_EQ(*m.loocv_mae, a.loocv.mae);
  EXPECT_EQ(m.data_sha256, sha256_file(study.labels));
  const auto md = read_file(dir / "a" / "report.md");
  for (const char* needle :
       {"CI (bootstrap videos)", "CI (bootstrap raters)", "paper D", "R² (uncentred", "1 - MAE",
        "Where the error comes from", "figures/dominance_values.png", "Per-scenario fits"})
    EXPECT_NE(md.find(needle), std::string::npos) << needle;
  ASSERT_TRUE(a.rater_variance && a.residual_variance);
  // Default panel: video effects dominate the residual, rater noise is a small part.
  EXPECT_LT(*a.rater_variance, 0.3 * *a.residual_variance);
  // A different seed changes the bootstrap intervals, and only those parts.
  auto other = job_for(study, dir / "c");
  other.seed = 6;
  (void)run_fit(other);
  EXPECT_NE(read_file(dir / "c" / "report.md"), md);
  EXPECT_EQ(read_file(dir / "c" / "model.json"), read_file(dir / "a" / "model.json"));
}

std::string fit_error(const std::string& labels_text) {
  const auto dir = pdm::testing::temp_dir();
  write_file_atomic(dir / "labels.csv", labels_text);
  FitJob job;
  job.labels_path = (dir / "labels.csv").string();
  job.bootstrap_replicates = 0;
  job.out_dir = dir / "out";
  try {
    (void)run_fit(job);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kHeader =
    "video,scenario,d,neighbor_dist,max_neighbors,planning_horizon,radius,pref_speed\n";

TEST(FitReport, RefusesTooFewVideosNanAndMissingColumnsNamingTheFile) {
  std::string few = kHeader;
  for (int i = 1; i <= 5; ++i)
    few += "PT-0" + std::to_string(i) + ",pass_through,0." + std::to_string(i) + "," +
           std::to_string(3 + i) + ",5," + std::to_string(2 * i) + ",0.5,1.5\n";
  const auto m1 = fit_error(few);
  EXPECT_NE(m1.find("labels.csv"), std::string::npos) << m1;
  EXPECT_NE(m1.find("5 videos"), std::string::npos) << m1;
  std::string nan = std::string(kHeader) + "PT-01,pass_through,nan,4,5,2,0.5,1.5\n";
  const auto m2 = fit_error(nan);
  EXPECT_NE(m2.find("labels.csv:2: d: expected a finite number, got 'nan'"), std::string::npos)
      << m2;
  const auto m3 = fit_error("video,scenario,d\nPT-01,pass_through,0.5\n");
  EXPECT_NE(m3.find("neighbor_dist: missing column"), std::string::npos) << m3;
}

}  // namespace
}  // namespace pdm::pipeline
