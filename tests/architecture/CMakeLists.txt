# docs/architecture.md's dependency table and README.md's layout table against the CMake files.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME architecture/TableMatchesCMake
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_architecture.py ${PROJECT_SOURCE_DIR})
set_tests_properties(architecture/TableMatchesCMake PROPERTIES TIMEOUT 30)
