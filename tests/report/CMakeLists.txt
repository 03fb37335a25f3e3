pdm_add_test(report SOURCES plot_test.cpp DEPS pdm::report)
