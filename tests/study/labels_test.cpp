#include "pdm/study/labels.h"

#include <gtest/gtest.h>

#include <cmath>

#include "db_probe.h"
#include "pdm/common/csv.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/study/import.h"
#include "study_fixtures.h"

namespace pdm::study {
namespace {

namespace fs = std::filesystem;

RatingRecord rec(std::string who, std::string video, int sub, int with, int dom, int conf) {
  return {std::move(who), std::move(video), {sub, with, dom, conf}};
}

// Videos V1, V2 (scenario A) and V3 (scenario B); answers (sub, with, dom, conf).
struct Fixture {
  std::vector<VideoInfo> videos{{"V1", "A", {}}, {"V2", "A", {}}, {"V3", "B", {}}, {"V4", "B", {}}};
  std::vector<RatingRecord> ratings{rec("r1", "V1", 2, 1, 4, 5), rec("r2", "V1", 1, 2, 5, 4),
                                    rec("r3", "V1", 3, 3, 3, 3), rec("r1", "V2", 4, 4, 2, 1),
                                    rec("r2", "V2", 5, 4, 1, 2), rec("r3", "V3", 2, 2, 4, 4),
                                    rec("r4", "V3", 1, 1, 5, 5), rec("r5", "V3", 3, 2, 4, 4)};
};

TEST(Labels, DominanceMatchesHandComputation) {
  Fixture f;
  const Labels l = compute_labels(f.videos, f.ratings);
  ASSERT_EQ(l.videos.size(), 3u);
  EXPECT_EQ(l.unrated, std::vector<std::string>{"V4"});
  // V1: means sub (2+1+3)/3 = 2, with 2, dom 4, conf 4 -> d = ((4 + 4 + 6-2 + 6-2) - 4)/16 = 0.75.
  const VideoLabel& v1 = l.videos[0];
  EXPECT_EQ(v1.n_raters, 3);
  EXPECT_EQ(v1.means, (std::array<double, 4>{2, 2, 4, 4}));
  EXPECT_EQ(v1.d, 0.75);
  // Per-rater d: 14/16, 14/16, 8/16; sd = sqrt(0.09375/2) = 0.21651, se = 0.125;
  // t(0.975, 2) = 4.302653 -> half width 0.537832.
  ASSERT_TRUE(v1.ci_low && v1.ci_high);
  EXPECT_NEAR(*v1.ci_low, 0.75 - 0.537832, 1e-6);
  EXPECT_NEAR(*v1.ci_high, 0.75 + 0.537832, 1e-6);
  // V2: means 4.5, 4, 1.5, 1.5 -> d = ((1.5 + 1.5 + 1.5 + 2) - 4)/16 = 0.15625; per-rater d
  // 3/16, 2/16, se = 0.03125, t(0.975, 1) = 12.706205 -> half 0.397069.
  EXPECT_EQ(l.videos[1].d, 0.15625);
  EXPECT_NEAR(*l.videos[1].ci_high - 0.15625, 0.397069, 1e-6);
  // V3: means 2, 5/3, 13/3, 13/3 -> d = ((26/3 + 4 + 13/3) - 4)/16 = 13/16.
  EXPECT_DOUBLE_EQ(l.videos[2].d, 0.8125);
  EXPECT_DOUBLE_EQ(l.videos[2].means[1], 5.0 / 3.0);
}

TEST(Labels, CronbachAlphaAndIccMatchHandComputation) {
  Fixture f;
  const Labels l = compute_labels(f.videos, f.ratings);
  ASSERT_EQ(l.reliability.size(), 3u);
  const Reliability& a = l.reliability[0];
  const Reliability& b = l.reliability[1];
  const Reliability& all = l.reliability[2];
  EXPECT_EQ(a.scope, "A");
  EXPECT_EQ(all.scope, "all");
  EXPECT_EQ(a.ratings, 5);
  EXPECT_EQ(all.ratings, 8);
  EXPECT_EQ(all.raters, 5);
  // Scenario A, reversed records (6-sub, 6-with, dom, conf): (4,5,4,5) (5,4,5,4) (3,3,3,3)
  // (2,2,2,1) (1,2,1,2). Item variances 5/2, 17/10, 5/2, 5/2 (sum 46/5); totals 18,18,12,7,6
  // have variance 166/5; alpha = 4/3 (1 - 46/166) = 80/83.
  EXPECT_NEAR(*a.cronbach_alpha, 80.0 / 83.0, 1e-12);
  // Scenario B: (4,4,4,4) (5,5,5,5) (3,4,4,4): item variances 1, 1/3, 1/3, 1/3; totals 16,20,15
  // variance 7; alpha = 4/3 (1 - 2/7) = 20/21.
  EXPECT_NEAR(*b.cronbach_alpha, 20.0 / 21.0, 1e-12);
  // All eight: item variances 111/56, 79/56, 2, 2 (sum 207/28), total variance 190/7:
  // alpha = 4/3 (1 - 207/760) = 553/570.
  EXPECT_NEAR(*all.cronbach_alpha, 553.0 / 570.0, 1e-12);
  // ICC over per-rater d in A: groups {14,14,8}/16 and {3,2}/16; N = 5, a = 2, grand 41/80,
  // SSB = 1083/2560, SSW = 49/512, MSB = 1083/2560, MSW = 49/1536, k0 = (5 - 13/5)/1 = 12/5.
  // ICC(1) = (MSB - MSW)/(MSB + (k0-1) MSW) = 751/898; ICC(1,k) = (MSB - MSW)/MSB = 3004/3249.
  EXPECT_NEAR(a.k0, 12.0 / 5.0, 1e-12);
  EXPECT_NEAR(*a.icc1, 751.0 / 898.0, 1e-12);
  EXPECT_NEAR(*a.icc1k, 3004.0 / 3249.0, 1e-12);
  // All: a = 3, N = 8, grand 5/8, SSB = 303/512, SSW = 77/512, MSB = 303/1024,
  // MSW = 77/2560, k0 = (8 - 22/8)/2 = 21/8 -> ICC(1) = 5444/7061, ICC(1,k) = 1361/1515.
  EXPECT_NEAR(*all.icc1, 5444.0 / 7061.0, 1e-12);
  EXPECT_NEAR(*all.icc1k, 1361.0 / 1515.0, 1e-12);
  // One video only: no between-video variance to speak of.
  EXPECT_FALSE(b.icc1);
}

TEST(Labels, StudentTQuantilesMatchTables) {
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.706205, 1e-5);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 4.302653, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228139, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 47), 2.011741, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.5, 5), 0.0, 1e-12);
  EXPECT_NEAR(student_t_quantile(0.025, 2), -4.302653, 1e-6);
}

TEST(Labels, FromDatabaseExcludesFlaggedAndWritesCsvs) {
  const fs::path dir = pdm::testing::temp_dir();
  const Manifest m = test::fixture_manifest(7);
  write_manifest(dir / "set", m);
  ImportOptions io;
  io.db = dir / "study.db";
  io.set = dir / "set";
  io.plan = test::data_dir() / "import/plan.csv";
  import_files(std::vector<fs::path>{test::data_dir() / "import/batch_raw.csv",
                                     test::data_dir() / "import/batch_resaved_cp1252.csv"},
               io);
  LabelOptions lo;
  lo.db = io.db;
  lo.labels_csv = dir / "labels.csv";
  lo.ratings_csv = dir / "ratings.csv";
  const Labels l = make_labels(lo);
  // Included: A1 (PT-03, PT-01), A6 (C-01, C-09), A7 (PT-03, PT-01). PT-03 from A1 (2,1,5,4)
  // and A7 (3,3,4,5): means 2.5, 2, 4.5, 4.5 -> d = ((9 + 3.5 + 4) - 4)/16 = 0.78125.
  const CsvTable t = parse_csv_table(read_file(dir / "labels.csv"), "labels.csv");
  ASSERT_EQ(t.rows.size(), 4u);
  const auto col = [&](const char* name) { return *t.column(name); };
  bool seen = false;
  for (const auto& row : t.rows) {
    if (row.fields[col("video")] != "PT-03") continue;
    seen = true;
    EXPECT_EQ(row.fields[col("n_raters")], "2");
    EXPECT_EQ(row.fields[col("d")], "0.78125");
    EXPECT_EQ(row.fields[col("neighbor_dist")], format_double(m.find("PT-03")->parameters[0]));
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(l.unrated.size(), 44u);
  const CsvTable r = parse_csv_table(read_file(dir / "ratings.csv"), "ratings.csv");
  EXPECT_EQ(r.header, (std::vector<std::string>{"participant", "video", "item", "value"}));
  EXPECT_EQ(r.rows.size(), 3u * 2u * 4u);
  EXPECT_EQ(test::scalar(io.db, "SELECT d FROM labels WHERE video = 'PT-03'"), "0.78125");

  lo.include_excluded = true;
  const Labels all = make_labels(lo);
  // Adds A2..A5 (11 videos). PT-11's only rater (the incomplete A5) left Confident empty, so it
  // has no label; PT-08 from A5 has all four items.
  EXPECT_EQ(all.videos.size(), 11u);
  EXPECT_NE(std::find(all.unrated.begin(), all.unrated.end(), "PT-11"), all.unrated.end());
  EXPECT_EQ(
      test::scalar(io.db, "SELECT n_raters, include_excluded FROM labels WHERE video = 'PT-08'"),
      "1|1");
}

}  // namespace
}  // namespace pdm::study
