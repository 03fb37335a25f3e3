# Complementary robot parameters (the paper's d_des = mean(1 - d_i)) for observed dominances.
add_executable(complementary_robot main.cpp)
target_link_libraries(complementary_robot PRIVATE pdm::navigation)
pdm_example(complementary_robot)
