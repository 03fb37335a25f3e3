# End-to-end tests of `pdm` verbs' option handling through the built binary.
pdm_add_test(cli SOURCES identify_import_test.cpp DEPS pdm::common)
add_dependencies(cli_tests pdm)
