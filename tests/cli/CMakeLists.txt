# End-to-end tests of `pdm` verbs' option handling through the built binary.
pdm_add_test(cli SOURCES identify_import_test.cpp DEPS pdm::common)
add_dependencies(cli_tests pdm)

# docs/cli.md (embedded into pdm as its help) against every command pdm lists.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME cli/HelpMatchesReference
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_help.py $<TARGET_FILE:pdm>
          ${PROJECT_SOURCE_DIR}/docs/cli.md)
set_tests_properties(cli/HelpMatchesReference PROPERTIES TIMEOUT 60)
