# SPDX-License-Identifier: MIT
# `xplore sweep --backend slurm` through a single-node Slurm on this machine, started by
# packaging/slurm-local.sh (needs root; skipped, with the reason, where Slurm cannot run:
# no root, no cgroup filesystem; daemons that fail with its configuration fail the test).
# About 40 s on a 2-core machine with the Slurm packages installed (Slurm starts in 2 to
# 11 s, the sweeps take the rest); the first time, installing them adds about 40 s.
add_test(NAME slurm.sweep_array_end_to_end
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep.sh $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(slurm.sweep_array_end_to_end PROPERTIES LABELS slurm TIMEOUT 900 SKIP_RETURN_CODE 77 COST 35)
