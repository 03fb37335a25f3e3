pdm_add_test(identify SOURCES tracks_test.cpp estimator_test.cpp validation_test.cpp
  tracker_test.cpp DEPS pdm::identify pdm::sim)
