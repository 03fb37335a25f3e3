pdm_add_test(identify SOURCES tracks_test.cpp DEPS pdm::identify)
