pdm_add_test(regression
  SOURCES fit_test.cpp model_test.cpp panel_test.cpp recovery_test.cpp
  DEPS pdm::regression)
