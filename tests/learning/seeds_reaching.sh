#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Learning check over seeds: runs a manifest once per seed and counts the seeds whose
# final evaluation of the learner's greedy policy reaches the goal:
#   seeds_reaching.sh XPLORE MANIFEST WORK_DIR SEEDS MIN_SUCCESS AT_LEAST AT_MOST [--set k=v ...]
# SEEDS is a comma-separated list of run seeds, e.g. 1,2,3,4,5.
# A seed counts when the last metrics row has eval_success >= MIN_SUCCESS. Passes when the
# count is in [AT_LEAST, AT_MOST]. Prints one line per seed.
set -euo pipefail
xplore=$1 manifest=$2 work=$3 seeds=$4 min_success=$5 at_least=$6 at_most=$7
shift 7
rm -rf "$work"
mkdir -p "$work"
count=0
for seed in ${seeds//,/ }; do
  out="$work/seed$seed"
  "$xplore" run "$manifest" --set run.seed="$seed" --set run.output="$out" --set trainer.progress=false "$@" > "$out.log" 2>&1 \
    || { echo "seed $seed: run failed"; tail -n 5 "$out.log"; exit 2; }
  metrics=$(find "$out" -name metrics.csv | head -n 1)
  line=$(awk -F, -v min="$min_success" '
    NR==1 { for (i = 1; i <= NF; i++) { if ($i == "eval_success") s = i; if ($i == "eval_return") r = i; if ($i == "qx/eval_success") q = i }
            if (!s) exit 2 }
    NR>1  { last = $s; ret = $r; qx = q ? $q : "-"; if ($s + 0 > 0 && !first) first = $1 }
    END   { printf "%s %.2f %.1f %s %s\n", (last + 0 >= min) ? "yes" : "no", last, ret, first ? first : "never", qx }' "$metrics") \
    || { echo "seed $seed: $metrics has no eval_success column"; exit 2; }
  read -r reached success ret first qx <<< "$line"
  [ "$reached" = yes ] && count=$((count + 1))
  echo "seed $seed: reached=$reached final eval_success=$success eval_return=$ret first_success_step=$first qx_eval_success=$qx"
done
n=$(echo "${seeds//,/ }" | wc -w)
echo "$count of $n seeds reached the goal (needs $at_least to $at_most)"
[ "$count" -ge "$at_least" ] && [ "$count" -le "$at_most" ]
