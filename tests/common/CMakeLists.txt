pdm_add_test(common SOURCES csv_test.cpp text_test.cpp files_test.cpp random_test.cpp stats_test.cpp motion_parameters_test.cpp parallel_test.cpp toml_test.cpp enum_names_test.cpp DEPS pdm::common)
