# Complementary robot parameters (the paper's d_des = mean(1 - d_i)) for observed dominances.
add_executable(complementary_robot main.cpp)
target_link_libraries(complementary_robot PRIVATE pdm::navigation pdm_build_flags)
set_target_properties(complementary_robot PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin/examples)
