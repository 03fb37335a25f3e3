# End-to-end tests of `pdm reproduce` (they run the pdm binary of this build tree).
find_package(nlohmann_json 3.11 REQUIRED)
pdm_add_test(reproduce
  SOURCES interrupt_test.cpp reference_test.cpp reproduce_support.cpp
  DEPS pdm::common nlohmann_json::nlohmann_json
  LABELS slow
  TIMEOUT 1500)
add_dependencies(reproduce_tests pdm)
