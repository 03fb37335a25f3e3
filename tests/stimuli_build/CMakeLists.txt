pdm_add_test(stimuli_build
  SOURCES build_test.cpp
  DEPS pdm::pipeline pdm::study pdm::scenarios pdm::renderer
  LABELS slow
  TIMEOUT 300)
