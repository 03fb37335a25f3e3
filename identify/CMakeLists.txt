# identify: trajectory import (ETH/UCY text formats, CSV), Bayesian estimation of the five motion
# parameters per pedestrian, and dominance from a PDM model. May use: common, sim, regression.
pdm_add_library(identify
  SOURCES src/tracks.cpp
  PUBLIC_DEPS pdm::common)
