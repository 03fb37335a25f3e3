# navigation: complementary robot parameters, the robot in the crowd, and the dominance-aware
# vehicle planner. May use: common, sim, scenarios, identify, regression, toml++.
find_package(tomlplusplus REQUIRED)
# toml++ header-only, as in scenarios/ (the imported target would pull in the shared library).
get_target_property(PDM_NAV_TOMLPP_INCLUDE tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)

pdm_add_library(navigation
  SOURCES src/complementary.cpp src/crowd.cpp src/crowd_identify.cpp src/vehicle.cpp src/vehicle_file.cpp
  PUBLIC_DEPS pdm::common pdm::regression
  PRIVATE_DEPS pdm::sim pdm::scenarios pdm::identify OpenMP::OpenMP_CXX
  INSTALL)
target_include_directories(pdm_navigation SYSTEM PRIVATE ${PDM_NAV_TOMLPP_INCLUDE})
