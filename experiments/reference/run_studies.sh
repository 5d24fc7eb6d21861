#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs reference studies one after another, one run at a time at one thread, at the
# lowest CPU priority (so the machine stays usable beside them). Submitting a study again
# skips its finished runs and resumes interrupted ones from their newest checkpoints, so
# the same command continues where a stopped session left off.
#   experiments/reference/run_studies.sh sparse_half_cheetah local_max_escape
#   experiments/reference/run_studies.sh quickstart_seeds   # the quickstart, seeds 1-10
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
xplore=${XPLORE:-$here/../../build/bin/xplore}
[[ $# -gt 0 ]] || { echo "usage: $0 STUDY..." >&2; exit 2; }
# nice alone does not reach across sessions: Linux shares the CPU between autogroups (one
# per session, as setsid or a new terminal makes) before it weighs nice values, so the
# group itself is made the lowest priority where the kernel allows it
echo 19 >/proc/self/autogroup 2>/dev/null || true
for study in "$@"; do
  echo "== $study $(date -u +%FT%TZ)"
  if [[ $study == quickstart_seeds ]]; then
    nice -n 19 "$xplore" sweep "$here/../quickstart.toml" --jobs 1 --seeds 1,2,3,4,5,6,7,8,9,10 \
      --output "$here/quickstart_seeds"
  else
    nice -n 19 "$xplore" sweep "$here/$study/sweep.toml" --jobs 1
  fi
  echo "== $study ended with status $? $(date -u +%FT%TZ)"
done
