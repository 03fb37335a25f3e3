#include "pdm/common/motion_parameters.h"

#include <gtest/gtest.h>

#include "pdm/common/error.h"

namespace {

TEST(MotionParameters, ReachableByNameAsWellAsByIndex) {
  const pdm::MotionParameters p{20.0, 7.0, 5.0, 0.6, 1.5};
  EXPECT_EQ(p[pdm::motion::planning_horizon], 5.0);
  EXPECT_EQ(pdm::motion_parameter(p, "planning_horizon"), 5.0);
  EXPECT_EQ(pdm::motion_parameter(p, "Planning Horizon"), 5.0);
  EXPECT_EQ(pdm::motion_parameter(p, "timeHorizon"), 5.0);
  EXPECT_EQ(pdm::motion_parameter(p, "pref_speed"), 1.5);
  EXPECT_EQ(pdm::motion_parameter_index("neighborDist"), pdm::motion::neighbor_dist);
  EXPECT_EQ(pdm::motion_parameter_index("radius"), pdm::motion::radius);
  EXPECT_EQ(pdm::motion_parameter_index("Max Neighbors"), pdm::motion::max_neighbors);
  EXPECT_FALSE(pdm::motion_parameter_index("horizon").has_value());
  static_assert(pdm::motion_parameter_index("pref_speed") == 4);
}

TEST(MotionParameters, UnknownNameIsAnErrorListingTheKeys) {
  try {
    pdm::require_motion_parameter_index("speed");
    FAIL() << "expected InputError";
  } catch (const pdm::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "unknown motion parameter 'speed' (expected one of neighbor_dist, max_neighbors, "
                 "planning_horizon, radius, pref_speed)");
  }
}

}  // namespace
