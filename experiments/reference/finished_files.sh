#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Lists the files of a study's finished runs that are committed (each run's metrics.csv,
# manifest.resolved.toml, plugins.txt and log.txt, its sweep log and status file), so a
# session can commit the runs that finished and leave the running ones:
#   git add $(experiments/reference/finished_files.sh experiments/reference/*/runs)
# Runs still going, or interrupted, are left out: their checkpoints are not committed, so
# a later session starts them again.
set -euo pipefail
for sweep in "$@"; do
  for status in "$sweep"/status/*; do
    [[ -f $status ]] || continue
    read -r state _ <"$status"
    [[ $state == done ]] || continue
    label=$(basename "$status")            # VARIANT_seedN
    run="$sweep/${label%_seed*}/seed${label##*_seed}"
    for f in metrics.csv manifest.resolved.toml plugins.txt log.txt; do
      [[ -f $run/$f ]] && echo "$run/$f"
    done
    echo "$status"
    [[ -f $sweep/logs/$label.log ]] && echo "$sweep/logs/$label.log"
  done
done
