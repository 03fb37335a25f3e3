pdm_add_test(sim
  SOURCES orca_core_test.cpp agent_tree_test.cpp obstacle_tree_test.cpp world_test.cpp
          orca_test.cpp physics_test.cpp blocks_parity_test.cpp
  DEPS pdm::sim)
# White-box tests of the kd-tree, obstacle tree and linear programs use the private headers.
target_include_directories(sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
