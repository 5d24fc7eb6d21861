#!/usr/bin/env bash
# Runs a manifest with the given overrides and asserts on its final evaluation:
#   expect_eval.sh XPLORE MANIFEST WORK_DIR COLUMN MIN [--set k=v ...]
# Passes when the last metrics row's COLUMN is at least MIN.
set -euo pipefail
xplore=$1 manifest=$2 work=$3 column=$4 min=$5
shift 5
rm -rf "$work"
"$xplore" run "$manifest" --set run.output="$work" --set trainer.progress=false "$@" | tail -n 5
metrics=$(find "$work" -name metrics.csv | head -n 1)
awk -F, -v col="$column" -v min="$min" '
  NR==1 { for (i = 1; i <= NF; i++) if ($i == col) c = i; if (!c) { print "no column " col; exit 2 } }
  NR>1  { last = $c }
  END   { printf "final %s = %.2f (needs >= %s)\n", col, last, min; exit !(last >= min) }' "$metrics"
