# sim: ORCA agents and obstacles with RVO2 semantics, kd-tree, linear programs, world stepping,
# and the optional Box2D physical layer. May use: common, Eigen, Box2D.
if(PDM_WITH_BOX2D)
  find_package(box2d REQUIRED)
  set(pdm_sim_physics src/physics.cpp)
  set(pdm_sim_box2d box2d::box2d)
else()
  # PhysicsLayer throws pdm::InputError: the runtime can be built without Box2D.
  set(pdm_sim_physics src/physics_unavailable.cpp)
  set(pdm_sim_box2d "")
endif()
pdm_add_library(sim
  SOURCES src/world.cpp src/orca.cpp src/orca_core.cpp src/agent_tree.cpp src/obstacle_tree.cpp
          src/trajectory.cpp ${pdm_sim_physics}
  PUBLIC_DEPS pdm::common
  PRIVATE_DEPS OpenMP::OpenMP_CXX ${pdm_sim_box2d}
  INSTALL)
