#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The extrapolation example's test: two seeds into a scratch folder, then checks on what
# it wrote. Every seed must reach MSE < 1e-7 within the step cap (the program exits 1
# otherwise), response.csv must be 401 rows of x and one column per seed over [-2, 2],
# response.png a non-empty PNG, and, per seed, the mean |output| off the training
# intervals must exceed the max |output| on them, recomputed here from response.csv.
#   check.sh PROGRAM WORK_DIR [extra options for the program]
set -euo pipefail
prog=$1 work=$2
shift 2
rm -rf "$work"
"$prog" --out "$work" --seeds 1,2 --max-steps 20000 "$@" || { echo "FAIL: extrapolation exited $?"; exit 1; }

csv="$work/response.csv" png="$work/response.png" summary="$work/summary.csv"
for f in "$csv" "$png" "$summary"; do [[ -s $f ]] || { echo "FAIL: $f missing or empty"; exit 1; }; done
[[ $(head -c 8 "$png" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || { echo "FAIL: $png is not a PNG"; exit 1; }
[[ $(head -n 1 "$csv") == "x,seed1,seed2" ]] || { echo "FAIL: header '$(head -n 1 "$csv")'"; exit 1; }

# shape, grid ends, and the inside/outside figures per seed straight from the CSV
awk -F, 'NR == 1 { next }
  NF != 3 { printf "FAIL: row %d has %d fields\n", NR, NF; bad = 1; exit }
  { rows++; if (rows == 1) first = $1; last = $1
    ax = $1 < 0 ? -$1 : $1
    for (c = 2; c <= 3; c++) { ay = $c < 0 ? -$c : $c
      if (ax >= 0.25 && ax <= 0.75) { if (ay > in_max[c]) in_max[c] = ay }
      else { out_sum[c] += ay; out_n[c]++ } } }
  END { if (bad) exit 1
    if (rows != 401 || first != -2 || last != 2) {
      printf "FAIL: %d rows from %s to %s, expected 401 from -2 to 2\n", rows, first, last; exit 1 }
    for (c = 2; c <= 3; c++) { m = out_sum[c] / out_n[c]
      printf "seed %d: max |y| inside %.3g, mean |y| outside %.3g (%.1fx)\n", c - 1, in_max[c], m, m / in_max[c]
      if (!(m > in_max[c])) { print "FAIL: outside does not exceed inside"; fail = 1 } }
    exit fail }' "$csv"

# the summary agrees: both seeds converged with the dense-grid MSE under 1e-7
awk -F, 'NR == 1 { next }
  { n++; if ($2 != 1 || !($6 < 1e-7)) { printf "FAIL: seed %s converged=%s grid MSE %s\n", $1, $2, $6; fail = 1 }
    if (!($10 + 0 > $7 + 0)) { printf "FAIL: seed %s summary outside %s <= inside %s\n", $1, $10, $7; fail = 1 } }
  END { if (n != 2) { printf "FAIL: %d summary rows\n", n; fail = 1 } exit fail }' "$summary"
echo "extrapolation: 2 seeds converged, CSV 401 x 3, PNG written, outside > inside"
