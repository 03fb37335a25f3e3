# Small programs that use pdmkit's runtime from C++ (docs/runtime-api.md). They link the exported
# targets only, exactly as a program in another project would: inside this tree they get the
# in-tree pdm:: targets, and configured on their own they find an installed pdmkit:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/path/to/prefix
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.25)
  project(pdmkit_examples LANGUAGES CXX)
  find_package(pdmkit 0.1 REQUIRED COMPONENTS identify navigation)
  set(PDM_EXAMPLES_OUTPUT_DIR ${CMAKE_BINARY_DIR}/bin/examples)
else()
  set(PDM_EXAMPLES_OUTPUT_DIR ${PROJECT_BINARY_DIR}/bin/examples)
endif()

# The examples' own warnings (pdmkit's build flags are private to its libraries).
function(pdm_example target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PDM_EXAMPLES_OUTPUT_DIR})
endfunction()

add_subdirectory(identify_dominance)
add_subdirectory(complementary_robot)
