# regression: PDM fitting (QR least squares, LOOCV, bootstrap), model files, synthetic rater
# panels. May use common and Eigen only (nlohmann-json is a private detail of the model files).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)

# The paper's model is embedded at build time so `--model paper` needs no file on disk.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS models/paper.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/models/paper.json PDM_PAPER_MODEL_JSON)
configure_file(src/builtin_models.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_models.cpp @ONLY)

pdm_add_library(regression
  SOURCES src/dataset.cpp src/fit.cpp src/stats.cpp src/model.cpp src/predict.cpp src/panel.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/builtin_models.cpp
  PUBLIC_DEPS pdm::common Eigen3::Eigen
  PRIVATE_DEPS $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>  # header-only
  INSTALL)
