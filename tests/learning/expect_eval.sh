#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs a manifest with the given overrides and asserts on its evaluations:
#   expect_eval.sh XPLORE MANIFEST WORK_DIR COLUMN MIN [--best] [--set k=v ...]
#   expect_eval.sh --read METRICS_CSV COLUMN MIN [--best]     (check a finished run only)
# Passes when the last metrics row's COLUMN is at least MIN; with --best, when any row's
# is (the task was solved within the budget). Fails (exit 2) when there is nothing to
# judge: no metrics.csv, no data row, no such column, or a row whose value is not a
# number (an empty cell is a missing evaluation, never a pass).
set -euo pipefail
if [ "${1:-}" = "--read" ]; then
  metrics=$2 column=$3 min=$4
  shift 4
else
  xplore=$1 manifest=$2 work=$3 column=$4 min=$5
  shift 5
fi
mode=last
if [ "${1:-}" = "--best" ]; then mode=best; shift; fi
if [ -z "${metrics:-}" ]; then
  rm -rf "$work"
  "$xplore" run "$manifest" --set run.output="$work" --set trainer.progress=false "$@" | tail -n 5
  metrics=$(find "$work" -name metrics.csv | head -n 1)
  [ -n "$metrics" ] || { echo "expect_eval: the run under $work wrote no metrics.csv" >&2; exit 2; }
fi
[ -s "$metrics" ] || { echo "expect_eval: $metrics is missing or empty" >&2; exit 2; }
awk -F, -v col="$column" -v min="$min" -v mode="$mode" -v file="$metrics" '
  function fail(why) { print "expect_eval: " file ": " why > "/dev/stderr"; failed = 1; exit 2 }
  NR==1 { for (i = 1; i <= NF; i++) if ($i == col) c = i
          if (!c) fail("no column " col)
          next }
  { if ($c !~ /^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$/)
      fail("row " NR - 1 " has no number in " col " (\"" $c "\")")
    v = $c + 0; last = v; rows++
    if (rows == 1 || v > best) best = v }
  END   { if (failed) exit 2
          if (!rows) { print "expect_eval: " file ": no data rows" > "/dev/stderr"; exit 2 }
          v = mode == "best" ? best : last
          printf "%s %s = %.2f (needs >= %s)\n", mode == "best" ? "best" : "final", col, v, min
          exit !(v >= min) }' "$metrics"
