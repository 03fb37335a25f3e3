# identify: trajectory import (ETH/UCY text formats, CSV), Bayesian estimation of the five motion
# parameters per pedestrian, and dominance from a PDM model. May use: common, sim, regression.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PDM_IDENTIFY_CAIRO REQUIRED IMPORTED_TARGET cairo)
pdm_add_library(identify
  SOURCES src/tracks.cpp src/homography.cpp src/estimator.cpp src/synthetic.cpp src/run.cpp
    src/tracker.cpp
  PUBLIC_DEPS pdm::common pdm::regression
  PRIVATE_DEPS pdm::sim OpenMP::OpenMP_CXX PkgConfig::PDM_IDENTIFY_CAIRO)
