pdm_add_test(scenarios
  SOURCES parse_test.cpp run_test.cpp corpus_test.cpp cli_test.cpp
  DEPS pdm::scenarios)
