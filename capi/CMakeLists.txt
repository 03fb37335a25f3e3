# capi: the C API pdm_c.h (opaque handles, status codes, no exceptions across the boundary) over
# the runtime, for other languages and ROS 2 nodes (docs/c-api.md). May use: common, sim,
# regression, identify, navigation. Installed as pdm::capi with <prefix>/include/pdm_c.h.
pdm_add_library(capi
  SOURCES src/pdm_c.cpp src/world.cpp src/tracker.cpp
  PRIVATE_DEPS pdm::common pdm::sim pdm::regression pdm::identify pdm::navigation
  INSTALL)
