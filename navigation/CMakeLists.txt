# navigation: complementary robot parameters, the robot in the crowd, and the dominance-aware
# vehicle planner. May use: common (and its TOML reader), sim, scenarios, identify, regression.

pdm_add_library(navigation
  SOURCES src/complementary.cpp src/crowd.cpp src/crowd_identify.cpp src/vehicle.cpp src/vehicle_file.cpp
  PUBLIC_DEPS pdm::common pdm::regression
  PRIVATE_DEPS pdm::sim pdm::scenarios pdm::identify OpenMP::OpenMP_CXX
  INSTALL)
