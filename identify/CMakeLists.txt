# identify: trajectory import (ETH/UCY text formats, CSV), Bayesian estimation of the five motion
# parameters per pedestrian, and dominance from a PDM model. May use: common, sim, regression.
# (Its top-view figure, tracks.png, is drawn by report/, which may use cairo.)
pdm_add_library(identify
  SOURCES src/tracks.cpp src/homography.cpp src/estimator.cpp src/synthetic.cpp src/run.cpp
    src/tracker.cpp src/oracle.cpp
  PUBLIC_DEPS pdm::common pdm::regression
  PRIVATE_DEPS pdm::sim
  INSTALL)
