# pipeline: the jobs that run things and write files: the stimulus build and its analyses
# (`pdm stimuli build|merge|analyse`), synthetic ratings, fitting (`pdm fit`) and the stages of
# `pdm reproduce` (docs/reproduce.md). The stimulus build lives here rather than in study/
# because it needs the renderer, which study/ may not use (docs/architecture.md). Figures and
# documents come from report/.
find_package(nlohmann_json 3.11 REQUIRED)

pdm_add_library(pipeline
  SOURCES src/fit.cpp src/render.cpp src/stimulus_build.cpp src/stimulus_design.cpp
          src/stimulus_analysis.cpp src/study_power.cpp src/synthetic_ratings.cpp
          src/reproduce.cpp src/reproduce_report.cpp
  PUBLIC_DEPS pdm::common pdm::regression pdm::renderer pdm::scenarios pdm::study pdm::report
  PRIVATE_DEPS pdm::navigation pdm::identify nlohmann_json::nlohmann_json)

# The navigation demonstrations of `pdm reproduce` read scenarios/navigation/*.toml from the
# source tree.
set_source_files_properties(src/reproduce.cpp PROPERTIES
  COMPILE_DEFINITIONS "PDM_REPRODUCE_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
