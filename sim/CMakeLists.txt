# sim: ORCA agents and obstacles with RVO2 semantics, kd-tree, linear programs, world stepping,
# and the optional Box2D physical layer. May use: common, Eigen, Box2D.
find_package(box2d REQUIRED)
pdm_add_library(sim
  SOURCES src/world.cpp src/orca.cpp src/orca_core.cpp src/agent_tree.cpp src/obstacle_tree.cpp
          src/trajectory.cpp src/physics.cpp
  PUBLIC_DEPS pdm::common
  PRIVATE_DEPS OpenMP::OpenMP_CXX box2d::box2d)
