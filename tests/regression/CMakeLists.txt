find_package(nlohmann_json 3.11 REQUIRED)
pdm_add_test(regression
  SOURCES fit_test.cpp model_test.cpp panel_test.cpp recovery_test.cpp rater_study.cpp
          rater_models_r_test.cpp rater_models_coverage_test.cpp power_test.cpp
          rater_model_file_test.cpp
  DEPS pdm::regression nlohmann_json::nlohmann_json)
