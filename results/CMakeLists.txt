# results: figures (cairo PNG + SVG), reports (Markdown + self-contained HTML) and the fit report.
# May use cairo and the libraries below it (DESIGN.md §1).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg cairo-png)

pdm_add_library(results
  SOURCES src/cairo_bytes.cpp src/plot.cpp src/report.cpp src/fit_report.cpp
          src/model_comparison.cpp
  PUBLIC_DEPS pdm::common pdm::regression
  PRIVATE_DEPS PkgConfig::CAIRO)

# Stimulus-set build and its analyses (`pdm stimuli build|merge|analyse`): here rather than in
# study/ because they need the renderer, which study/ may not use (DESIGN.md §1).
find_package(nlohmann_json 3.11 REQUIRED)
target_sources(pdm_results PRIVATE src/stimulus_build.cpp src/stimulus_analysis.cpp
                                   src/synthetic_ratings.cpp)
target_link_libraries(pdm_results PUBLIC pdm::renderer pdm::scenarios pdm::study
                                  PRIVATE nlohmann_json::nlohmann_json)

# Navigation figures (`pdm navigate -o`, `pdm vehicle --figure`): here because navigation/ may
# not use results/ (DESIGN.md §1).
target_sources(pdm_results PRIVATE src/navigation_figure.cpp)
target_link_libraries(pdm_results PUBLIC pdm::navigation)

# `pdm reproduce`: the whole study as resumable stages, and its report (docs/reproduce.md). The
# navigation demonstrations read scenarios/navigation/*.toml from the source tree.
target_sources(pdm_results PRIVATE src/reproduce.cpp src/reproduce_report.cpp)
target_link_libraries(pdm_results PRIVATE pdm::navigation)

# The top view of `pdm identify` (tracks.png): cairo is not a dependency of the runtime.
target_sources(pdm_results PRIVATE src/identify_figure.cpp)
target_link_libraries(pdm_results PUBLIC pdm::identify)
set_source_files_properties(src/reproduce.cpp PROPERTIES
  COMPILE_DEFINITIONS "PDM_REPRODUCE_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
