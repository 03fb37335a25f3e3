# cluster: the generated Slurm scripts run without Slurm (stand-in pdm and sbatch), and the real
# thing on a one-node Slurm cluster on loopback (tools/slurm-local.sh; skipped when Slurm is not
# installed, failing instead when PDM_REQUIRE_SLURM=1 as in CI). The Slurm tests run bin/pdm.
pdm_add_test(cluster
  SOURCES scripts_test.cpp slurm_local_test.cpp
  DEPS pdm::cluster
  LABELS slow
  TIMEOUT 400)
add_dependencies(cluster_tests pdm)
