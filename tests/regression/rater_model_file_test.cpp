// model.json of the rater-aware forms: round trip, refusals naming the field, and the ordinal
// model's prediction (the implied dominance, checked against its closed form at rater sd 0).
#include <gtest/gtest.h>

#include <cmath>

#include "pdm/common/error.h"
#include "pdm/regression/mixed.h"
#include "pdm/regression/ordinal.h"

namespace pdm::regression {
namespace {

Model mixed_model() {
  Model m = paper_model();
  m.kind = ModelKind::mixed;
  m.mixed = MixedComponents{0.05, 0.17, 0.16};
  return m;
}

Model ordinal_model() {
  Model m = paper_model();
  m.kind = ModelKind::ordinal;
  m.coefficients.d = {0.2, -0.5, -2.4, 0.1, 1.0};
  m.ordinal = OrdinalParameters{{1.3, 2.5, 3.6, 4.9}, 0.55};
  return m;
}

std::string error_of(const std::string& text) {
  try {
    (void)model_from_json(text, "m.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RaterModelFile, MixedAndOrdinalFormsRoundTrip) {
  for (const Model& m : {mixed_model(), ordinal_model()}) {
    const std::string text = model_to_json(m);
    const Model back = model_from_json(text, "m.json");
    EXPECT_EQ(back.kind, m.kind);
    EXPECT_EQ(model_form_text(back), model_form_text(m));
    EXPECT_EQ(model_to_json(back), text);
  }
  EXPECT_NE(model_to_json(mixed_model()).find("\"form\": \"mixed_no_intercept\""),
            std::string::npos);
  EXPECT_NE(model_to_json(ordinal_model()).find("\"form\": \"ordinal_logit\""), std::string::npos);
}

TEST(RaterModelFile, RefusesMembersOfOtherFormsAndBadThresholds) {
  std::string ols_with_ordinal = model_to_json(ordinal_model());
  ols_with_ordinal.replace(ols_with_ordinal.find("ordinal_logit"), 13, "no_intercept");
  EXPECT_NE(error_of(ols_with_ordinal).find("m.json: ordinal: only ordinal_logit has it"),
            std::string::npos);
  std::string bad = model_to_json(ordinal_model());
  bad.replace(bad.find("2.5"), 3, "0.5");
  EXPECT_NE(error_of(bad).find("ordinal.thresholds: expected increasing thresholds"),
            std::string::npos);
  std::string unknown = model_to_json(mixed_model());
  unknown.replace(unknown.find("mixed_no_intercept"), 18, "mixed_ridge");
  EXPECT_NE(error_of(unknown).find("form: expected"), std::string::npos);
}

TEST(RaterModelFile, RefusesNumbersBeyondDoubleAsInputError) {
  std::string huge = model_to_json(mixed_model());
  huge.replace(huge.find("0.17"), 4, "0.17e60220");  // found by fuzz/model_file_fuzz
  EXPECT_NE(error_of(huge).find("m.json: not valid JSON: a number is out of the range"),
            std::string::npos);
}

TEST(RaterModelFile, OrdinalPredictsTheImpliedDominance) {
  Model m = ordinal_model();
  m.ordinal->rater_sd = 0;
  const MotionParameters p = default_motion_parameters();  // x = 0, η = 0
  double above = 0;
  for (double a : m.ordinal->thresholds)
    above += 1.0 / (1.0 + std::exp(a));  // P(y > k) = logistic(η - α_k)
  EXPECT_NEAR(m.predict(p), above / 4.0, 1e-12);
  m.ordinal->rater_sd = 0.55;
  const double d = m.predict(p);
  EXPECT_GT(d, 0.0);
  EXPECT_LT(d, 1.0);
}

}  // namespace
}  // namespace pdm::regression
