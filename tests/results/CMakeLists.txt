pdm_add_test(results SOURCES plot_test.cpp fit_report_test.cpp synthetic_ratings_test.cpp
  DEPS pdm::results pdm::regression)
