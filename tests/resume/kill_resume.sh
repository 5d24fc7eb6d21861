#!/usr/bin/env bash
# Kills a run with SIGKILL at a random moment after its first checkpoint, resumes it, and
# checks that its metrics.csv equals an uninterrupted run's (wall-clock columns aside).
#   kill_resume.sh XPLORE MANIFEST WORK_DIR [--set k=v ...]
set -euo pipefail
xplore=$1 manifest=$2 work=$3
shift 3
rm -rf "$work" && mkdir -p "$work"
common=(--set trainer.progress=false "$@")

"$xplore" run "$manifest" --set run.output="$work/reference" "${common[@]}" >"$work/reference.log"
reference=$(find "$work/reference" -name metrics.csv)

"$xplore" run "$manifest" --set run.output="$work/killed" "${common[@]}" >"$work/killed.log" &
pid=$!
run_dir=""
for _ in $(seq 1 600); do
  run_dir=$(dirname "$(find "$work/killed" -name metrics.csv 2>/dev/null | head -n 1)" 2>/dev/null || true)
  [[ -n $run_dir && -n $(ls "$run_dir/checkpoints" 2>/dev/null) ]] && break
  sleep 0.05
done
delay=$(awk -v r="$RANDOM" 'BEGIN { printf "%.2f", (r % 100) / 100.0 * 0.8 }')
sleep "$delay"
if ! kill -9 "$pid" 2>/dev/null; then
  echo "the run finished before it could be killed; lengthen the budget"; exit 1
fi
wait "$pid" 2>/dev/null || true
killed_rows=$(($(wc -l <"$run_dir/metrics.csv") - 1))
echo "killed after ${delay}s past the first checkpoint, with $killed_rows metrics rows written"

"$xplore" resume "$run_dir" >"$work/resume.log"
grep -m1 '^resume' "$work/resume.log"
strip() { cut -d, -f1-3,6- "$1"; }  # drop wall_time_s and steps_per_s
if diff <(strip "$reference") <(strip "$run_dir/metrics.csv") >"$work/diff.txt"; then
  echo "resumed run: metrics.csv identical to the uninterrupted run ($(($(wc -l <"$reference") - 1)) rows)"
else
  echo "resumed run differs from the uninterrupted run:"; cat "$work/diff.txt"; exit 1
fi
