# scenarios: the four study scenarios as TOML data files, their loader and validation, running
# them through the simulator, and trajectory CSV output. May use: common, sim, toml++.
find_package(tomlplusplus REQUIRED)
# toml++ is used header-only (TOML_HEADER_ONLY, its default) so that its parser is compiled, and
# instrumented, with our own code; the imported target would force the shared library.
get_target_property(PDM_TOMLPP_INCLUDE tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)

pdm_add_library(scenarios
  SOURCES src/parse.cpp src/expand.cpp src/override.cpp src/geometry.cpp src/run.cpp
          src/trajectory_io.cpp
  PUBLIC_DEPS pdm::common pdm::sim)
target_include_directories(pdm_scenarios SYSTEM PRIVATE ${PDM_TOMLPP_INCLUDE})
