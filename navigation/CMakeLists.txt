# navigation: complementary robot parameters, the robot in the crowd, and the dominance-aware
# vehicle planner. May use: common, sim, scenarios, identify, regression.
pdm_add_library(navigation
  SOURCES src/complementary.cpp
  PUBLIC_DEPS pdm::common)
