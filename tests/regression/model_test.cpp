// Model files: the built-in paper model, byte-stable round trips, validation with clear messages.
#include "pdm/regression/model.h"

#include <gtest/gtest.h>

#include <fstream>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/regression/panel.h"
#include "testing.h"

namespace pdm::regression {
namespace {

std::string load_error(const std::string& text) {
  try {
    (void)model_from_json(text, "m.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(Model, PaperModelIsBuiltInWithThePublishedCoefficients) {
  const Model m = load_model("paper");
  EXPECT_EQ(m.name, "paper");
  EXPECT_EQ(m.form, FitForm::no_intercept);
  const std::array<double, 5> d{0.01, -0.07, -0.41, 0.05, 0.14};
  EXPECT_EQ(m.coefficients.d, d);
  EXPECT_EQ(m.n, 48);
  ASSERT_TRUE(m.loocv_mae);
  EXPECT_DOUBLE_EQ(*m.loocv_mae, 0.15);
  // The default agent scores 0; the shortest planning horizon alone gives 0.41 * 2 = 0.82.
  EXPECT_NEAR(m.predict(default_motion_parameters()), 0.0, 1e-15);
  auto p = default_motion_parameters();
  p[2] = 1.0;
  EXPECT_NEAR(m.predict(p), 0.82, 1e-12);
}

TEST(Model, JsonRoundTripIsByteIdentical) {
  const std::string first = model_to_json(paper_model());
  const std::string second = model_to_json(model_from_json(first, "x"));
  EXPECT_EQ(first, second);
  EXPECT_NE(first.find("\"format_version\": 1"), std::string::npos);
}

TEST(Model, FittedModelCarriesHashStatisticsAndLoocv) {
  const auto videos = uniform_design(12, 5);
  const auto panel = simulate_panel(videos, balanced_plan(videos, 200, 6, 5), paper_model(), {}, 5);
  auto data = panel_dataset(videos, panel_ratings(panel));
  data.sha256 = "ab";
  const auto f = fit(data, {});
  const auto cv = leave_one_out(data, {});
  const Model m = model_from_fit(f, data, &cv, fit_per_scenario(data, {}));
  const Model back = model_from_json(model_to_json(m), "x");
  EXPECT_EQ(back.data_sha256, "ab");
  EXPECT_EQ(back.n, 48);
  EXPECT_EQ(*back.loocv_mae, cv.mae);  // shortest round-trip floats re-read to the same bits
  EXPECT_EQ(back.coefficients.d, f.motion_coefficients());
  EXPECT_EQ(back.per_scenario.size(), 4u);
  EXPECT_EQ(back.statistics->r2_uncentred, f.r2_uncentred);
  for (size_t i = 0; i < data.rows.size(); ++i)
    EXPECT_NEAR(back.predict(data.rows[i].parameters), f.fitted[i], 1e-12);
}

TEST(Model, RefusesAnotherFormatVersionClearly) {
  const std::string good = model_to_json(paper_model());
  const auto message = load_error(replace(good, "\"format_version\": 1", "\"format_version\": 2"));
  EXPECT_EQ(message,
            "m.json: format_version: model format version 2 is not supported (this pdm reads "
            "version 1)");
}

TEST(Model, RefusesBrokenFilesNamingTheField) {
  const std::string good = model_to_json(paper_model());
  EXPECT_NE(load_error(replace(good, "pdmkit-pdm-model", "other")).find("m.json: format:"),
            std::string::npos);
  EXPECT_NE(load_error(replace(good, "\"radius\": 0.05", "\"radius\": \"x\""))
                .find("coefficients.radius: expected a number"),
            std::string::npos);
  EXPECT_NE(load_error(replace(good, "\"radius\": 0.05", "\"radios\": 0.05"))
                .find("coefficients.radios: unknown parameter key"),
            std::string::npos);
  EXPECT_NE(load_error(replace(good, "\"half_ranges\": {\n      \"neighbor_dist\": 13.5",
                               "\"half_ranges\": {\n      \"neighbor_dist\": 0"))
                .find("half_ranges.neighbor_dist: must be > 0"),
            std::string::npos);
  EXPECT_NE(load_error(replace(good, "\"form\": \"no_intercept\"", "\"form\": \"cubic\""))
                .find("form: expected"),
            std::string::npos);
  EXPECT_NE(load_error("{ nope").find("m.json: not valid JSON"), std::string::npos);
  EXPECT_NE(load_error("[]").find("expected a JSON object"), std::string::npos);
}

TEST(Model, LoadsFromAFile) {
  const auto path = pdm::testing::temp_dir() / "model.json";
  write_file_atomic(path, model_to_json(paper_model()));
  EXPECT_EQ(load_model(path.string()).coefficients.d, paper_model().coefficients.d);
  EXPECT_THROW((void)load_model((pdm::testing::temp_dir() / "absent.json").string()), InputError);
}

}  // namespace
}  // namespace pdm::regression
