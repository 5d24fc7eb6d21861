#!/usr/bin/env bash
# Runs a manifest with the given overrides and asserts on its evaluations:
#   expect_eval.sh XPLORE MANIFEST WORK_DIR COLUMN MIN [--best] [--set k=v ...]
# Passes when the last metrics row's COLUMN is at least MIN; with --best, when any row's
# is (the task was solved within the budget).
set -euo pipefail
xplore=$1 manifest=$2 work=$3 column=$4 min=$5
shift 5
mode=last
if [ "${1:-}" = "--best" ]; then mode=best; shift; fi
rm -rf "$work"
"$xplore" run "$manifest" --set run.output="$work" --set trainer.progress=false "$@" | tail -n 5
metrics=$(find "$work" -name metrics.csv | head -n 1)
awk -F, -v col="$column" -v min="$min" -v mode="$mode" '
  NR==1 { for (i = 1; i <= NF; i++) if ($i == col) c = i; if (!c) { print "no column " col; exit 2 } }
  NR>1  { last = $c; if (NR == 2 || $c + 0 > best) best = $c + 0 }
  END   { v = mode == "best" ? best : last
          printf "%s %s = %.2f (needs >= %s)\n", mode == "best" ? "best" : "final", col, v, min; exit !(v >= min) }' "$metrics"
