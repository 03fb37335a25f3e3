# report: figures (cairo PNG + SVG), documents (Markdown + self-contained HTML) and the pages of
# the fit report, all drawn from plain data structs: no simulation and no reading of inputs.
# The navigation and identification figures draw those libraries' result types, so report/
# links them; it never links pipeline/ (docs/architecture.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg cairo-png)

pdm_add_library(report
  SOURCES src/cairo_bytes.cpp src/plot.cpp src/report.cpp src/model_comparison.cpp src/fit_report.cpp
          src/navigation_figure.cpp src/identify_figure.cpp
  PUBLIC_DEPS pdm::common pdm::regression pdm::navigation pdm::identify
  PRIVATE_DEPS PkgConfig::CAIRO)
