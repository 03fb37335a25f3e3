# regression: PDM fitting (QR least squares, LOOCV, bootstrap), the rater-aware mixed and ordinal
# models, model files, synthetic rater panels and the study-size analysis. May use common, Eigen
# and NLopt (nlohmann-json is a private detail of the model files).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
# Debian's libnlopt-cxx-dev (nlopt.hpp) installs its CMake package as nlopt_cxx; libnlopt-dev's
# is plain NLopt. nlopt.hpp wraps the C API, so either library serves.
find_package(NLopt 2.7 REQUIRED CONFIG)
find_package(Threads REQUIRED)
if(TARGET NLopt::nlopt_cxx)
  set(PDM_NLOPT_TARGET NLopt::nlopt_cxx)
else()
  set(PDM_NLOPT_TARGET NLopt::nlopt)
endif()

# The paper's model is embedded at build time so `--model paper` needs no file on disk.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS models/paper.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/models/paper.json PDM_PAPER_MODEL_JSON)
configure_file(src/builtin_models.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_models.cpp @ONLY)

pdm_add_library(regression
  SOURCES src/dataset.cpp src/fit.cpp src/stats.cpp src/model.cpp src/predict.cpp src/panel.cpp
          src/mixed.cpp src/ordinal.cpp src/power.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/builtin_models.cpp
  PUBLIC_DEPS pdm::common Eigen3::Eigen
  PRIVATE_DEPS $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>  # header-only
               ${PDM_NLOPT_TARGET} Threads::Threads
  INSTALL)
