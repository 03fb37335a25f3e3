# results: figures (cairo PNG + SVG), reports (Markdown + self-contained HTML) and the fit report.
# May use cairo and the libraries below it (DESIGN.md §1).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg cairo-png)

pdm_add_library(results
  SOURCES src/plot.cpp src/report.cpp src/fit_report.cpp
  PUBLIC_DEPS pdm::common pdm::regression
  PRIVATE_DEPS PkgConfig::CAIRO)
