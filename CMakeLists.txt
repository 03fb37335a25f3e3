cmake_minimum_required(VERSION 3.25)
project(pdmkit VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Pedestrian dominance modelling: crowd simulation, stimuli, perception study, PDM, runtime")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PDM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PDM_BUILD_TESTS "Build the test suite" ON)
option(PDM_BUILD_BENCH "Build the benchmarks" ON)
option(PDM_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(pdm)

# Libraries, bottom to top. Each folder is one library; its CMakeLists states what it may use.
add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(scenarios)
add_subdirectory(regression)
add_subdirectory(renderer)
add_subdirectory(study)
add_subdirectory(identify)
add_subdirectory(navigation)
add_subdirectory(results)
add_subdirectory(cli)

if(PDM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PDM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
