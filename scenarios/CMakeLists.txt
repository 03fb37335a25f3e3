# scenarios: the four study scenarios as TOML data files, their loader and validation, running
# them through the simulator, and trajectory CSV output. May use: common (and its TOML reader),
# sim.

# The study scenarios, in the paper's order, embedded into the library at build time.
set(PDM_STUDY_SCENARIOS
  ${CMAKE_CURRENT_SOURCE_DIR}/pass_through.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/corridor.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/standing_group.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/narrow_exit.toml)
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp)
add_custom_command(OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} "-DOUTPUT=${embedded}" "-DINPUTS=${PDM_STUDY_SCENARIOS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${PDM_STUDY_SCENARIOS} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the study scenario files"
  VERBATIM)

pdm_add_library(scenarios
  SOURCES src/parse.cpp src/expand.cpp src/override.cpp src/geometry.cpp src/run.cpp
          src/trajectory_io.cpp src/study.cpp ${embedded}
  PUBLIC_DEPS pdm::common pdm::sim
  INSTALL)
