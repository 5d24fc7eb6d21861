#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Learning check over a sweep: runs every run of a sweep file (into WORK_DIR), then checks
# how many seeds of each named variant reached the goal, as `xplore sweep status` counts
# them (eval_success >= 0.5 in any evaluation; the table also says how many at the end):
# With --readme FILE, the table the sweep printed must also be FILE's, line for line (the
# README's promise), wherever the kernels in use are the AVX2 or AVX-512 ones, which give
# the same bits; the baseline kernels round differently and print other figures.
#   sweep_reaching.sh XPLORE SWEEP WORK_DIR [--readme FILE] LABEL:AT_LEAST:AT_MOST...
set -euo pipefail
xplore=$1 sweep=$2 work=$3
shift 3
readme=""
if [[ ${1:-} == --readme ]]; then
  readme=$2
  shift 2
fi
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
if [[ -n $readme ]]; then
  # the table: its header line up to the blank line after it (in the README, to the fence)
  table() { awk '/^  method .*reached the goal/ { on = 1 } on && (/^$/ || /^```/) { exit } on' "$1"; }
  printed=$(table "$work/sweep.txt") promised=$(table "$readme")
  isa=$("$xplore" version | awk '$1 == "isa:" { print $2 }')
  if [[ -z $promised ]]; then
    echo "no table in $readme"; ok=false
  elif [[ $isa != avx2 && $isa != avx512 ]]; then
    echo "the table is not compared with $readme's: the $isa kernels round differently"
  elif [[ $printed == "$promised" ]]; then
    echo "the table is $readme's, line for line"
  else
    echo "the table differs from $readme's (-: $readme, +: printed):"
    diff <(echo "$promised") <(echo "$printed") || true
    ok=false
  fi
fi
$ok
