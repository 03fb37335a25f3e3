# One GoogleTest binary per library (tests/<lib>/), CTest names "<lib>/<Suite>.<Test>".
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(pdm_testing STATIC support/test_main.cpp support/testing.cpp)
add_library(pdm::testing ALIAS pdm_testing)
target_include_directories(pdm_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(pdm_testing PUBLIC GTest::gtest pdm::common PRIVATE pdm_build_flags)
# ../shared sits beside the checkout in CI; tests that need it skip with a message when absent,
# or fail when PDM_REQUIRE_SHARED=1 (.ci/run sets it).
target_compile_definitions(pdm_testing PUBLIC
  PDM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PDM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  PDM_BINARY_DIR="${PROJECT_BINARY_DIR}")

foreach(lib common sim scenarios regression renderer study study_server study_site identify navigation report pipeline stimuli_build reproduce cluster examples cli runtime_install architecture)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
