pdm_add_test(pipeline SOURCES fit_test.cpp stimulus_design_test.cpp synthetic_ratings_test.cpp
  DEPS pdm::pipeline pdm::regression)
