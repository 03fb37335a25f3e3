# Runs the example programs (examples/) on small synthetic inputs and checks their tables against
# the library calls they wrap. Only when the examples are built (PDM_BUILD_EXAMPLES).
if(TARGET identify_dominance AND TARGET complementary_robot)
  pdm_add_test(examples SOURCES examples_test.cpp DEPS pdm::identify pdm::navigation)
  target_compile_definitions(examples_tests PRIVATE
    PDM_EXAMPLE_IDENTIFY="$<TARGET_FILE:identify_dominance>"
    PDM_EXAMPLE_COMPLEMENTARY="$<TARGET_FILE:complementary_robot>")
  add_dependencies(examples_tests identify_dominance complementary_robot)
endif()
