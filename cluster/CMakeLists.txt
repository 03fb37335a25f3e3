# cluster: Slurm job-array scripts (and their submission) for stimulus-set builds and identify
# batches; Slurm schedules, pdm runs in each task. May use: common.
pdm_add_library(cluster
  SOURCES src/slurm.cpp src/identify_index.cpp src/process.cpp
  PUBLIC_DEPS pdm::common)
