#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Does a run hold steady? Runs (or reads) a run and turns its log.txt and metrics.csv into
# steady.csv: per evaluation the resident memory, the iterations per second since the
# previous evaluation, and the time of the checkpoint written there. Fails when the
# resident memory after warm-up (from the second evaluation on) leaves a band of +-2%
# around its value at that evaluation; the speed and the checkpoint times are reported,
# never asserted (timings are not tests).
#   steady.sh XPLORE MANIFEST WORK_DIR [--set k=v ...]     run it, then check
#   steady.sh --read RUN_DIR                               check a run made before
set -euo pipefail
if [[ $1 == --read ]]; then
  run_dir=$2
else
  xplore=$1 manifest=$2 work=$3
  shift 3
  rm -rf "$work" && mkdir -p "$work"
  "$xplore" run "$manifest" --set run.output="$work" --set trainer.progress=false "$@" >"$work/run.log" 2>&1 ||
    { cat "$work/run.log"; echo "FAIL: the run failed"; exit 1; }
  run_dir=$(dirname "$(find "$work" -name metrics.csv | head -n 1)")
fi
out=$run_dir/steady.csv
awk -F, '
  FNR == 1 && FILENAME ~ /metrics.csv$/ { for (i = 1; i <= NF; i++) { if ($i == "step") s = i; if ($i == "wall_time_s") w = i }; next }
  FILENAME ~ /metrics.csv$/ { wall[$s] = $w; order[++n] = $s; next }
  /^memory  step / { split($0, f, " +"); rss[f[3]] = f[5] }
  /^checkpoint  step / { split($0, f, " +"); ckpt[f[3]] = f[7] }
  END {
    print "step,resident_mib,iterations_per_s,checkpoint_s"
    prev_step = 0; prev_wall = 0
    for (k = 1; k <= n; k++) {
      st = order[k]
      rate = (wall[st] > prev_wall) ? (st - prev_step) / (wall[st] - prev_wall) : ""
      printf "%s,%s,%s,%s\n", st, rss[st], rate == "" ? "" : sprintf("%.1f", rate), (st in ckpt) ? ckpt[st] : ""
      prev_step = st; prev_wall = wall[st]
    }
  }' "$run_dir/metrics.csv" FS=' ' "$run_dir/log.txt" >"$out"
rows=$(($(wc -l <"$out") - 1))
((rows >= 4)) || { cat "$out"; echo "FAIL: $rows evaluations with a resident-memory line; give the run at least 4"; exit 1; }
awk -F, '
  NR == 1 { next }
  NR == 2 { next }                               # the first evaluation: still warming up
  base == "" { base = $2 }
  { if (lo == "" || $2 < lo) lo = $2; if ($2 > hi) hi = $2
    if ($3 != "") { r[++m] = $3 } if ($4 != "") { c[++q] = $4 } }
  END {
    printf "resident memory after warm-up: %.1f MiB, then %.1f .. %.1f MiB (%+.2f%% .. %+.2f%%)\n", base, lo, hi,
           100 * (lo - base) / base, 100 * (hi - base) / base
    if (m >= 2) printf "iterations/s between evaluations: first %s, last %s\n", r[1], r[m]
    if (q >= 2) printf "checkpoint seconds: first %s, last %s\n", c[1], c[q]
    if (hi > 1.02 * base || lo < 0.98 * base) { print "FAIL: resident memory left the +-2% band"; exit 1 }
  }' "$out"
echo "ok: $rows evaluations, the curve is $out"
