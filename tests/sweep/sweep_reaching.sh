#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Learning check over a sweep: runs every run of a sweep file (into WORK_DIR), then checks
# how many seeds of each named variant reached the goal, as `xplore sweep status` counts
# them (eval_success >= 0.5 in any evaluation; the table also says how many at the end):
#   sweep_reaching.sh XPLORE SWEEP WORK_DIR LABEL:AT_LEAST:AT_MOST...
set -euo pipefail
xplore=$1 sweep=$2 work=$3
shift 3
rm -rf "$work" && mkdir -p "$work"
"$xplore" sweep "$sweep" --output "$work" --jobs 2 >"$work/sweep.txt" 2>&1 || { cat "$work/sweep.txt"; exit 2; }
sed -n '/^sweep .*runs:/,$p' "$work/sweep.txt"
ok=true
for claim in "$@"; do
  IFS=: read -r label at_least at_most <<<"$claim"
  reached=$(awk -v l="$label" '$1 == l && / of [0-9]+ seeds \([0-9]+ at the end\)$/ { print $(NF - 7) }' "$work/sweep.txt")
  if [[ -z $reached ]]; then
    echo "no outcome for '$label'"; ok=false
  elif ((reached < at_least || reached > at_most)); then
    echo "$label: $reached seeds reached the goal, expected $at_least to $at_most"; ok=false
  else
    echo "$label: $reached seeds reached the goal (expected $at_least to $at_most)"
  fi
done
$ok
