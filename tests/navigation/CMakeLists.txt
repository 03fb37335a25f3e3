pdm_add_test(navigation SOURCES complementary_test.cpp crowd_identify_test.cpp crowd_test.cpp figure_test.cpp vehicle_test.cpp DEPS pdm::navigation pdm::report pdm::identify)
