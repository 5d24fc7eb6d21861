#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Kills a run with SIGKILL at a random moment after its first checkpoint, resumes it, and
# checks that the resume restored a checkpoint (a resume from step 0 restores nothing, so
# it fails the test) and that its metrics.csv equals an uninterrupted run's (wall-clock
# columns aside).
#   kill_resume.sh XPLORE MANIFEST WORK_DIR [--set k=v ...]
set -euo pipefail
xplore=$1 manifest=$2 work=$3
shift 3
rm -rf "$work" && mkdir -p "$work"
common=(--set trainer.progress=false "$@")

"$xplore" run "$manifest" --set run.output="$work/reference" "${common[@]}" >"$work/reference.log"
reference=$(find "$work/reference" -name metrics.csv)

rows_total=$(($(wc -l <"$reference") - 1))
has_checkpoint() { compgen -G "$1/checkpoints/*.ckpt" >/dev/null; }
# One attempt: start the run, kill it at a random moment after a random number of metrics
# rows, once a checkpoint exists (rows and checkpoints have their own periods), plus a
# random fraction of a row's time.
# Returns 1 when the run finished before the kill landed (a busy machine can stall the
# poll); the caller then tries another moment.
attempt() {
  rm -rf "$work/killed"
  "$xplore" run "$manifest" --set run.output="$work/killed" "${common[@]}" >"$work/killed.log" &
  pid=$!
  target=$((2 + RANDOM % (rows_total * 2 / 3 - 2)))
  jitter=$(awk -v r="$RANDOM" 'BEGIN { printf "%.3f", (r % 100) / 1000.0 }')
  run_dir=""
  local ready=false
  for _ in $(seq 1 3000); do
    metrics=$(find "$work/killed" -name metrics.csv 2>/dev/null | head -n 1 || true)
    if [[ -n $metrics ]]; then
      run_dir=$(dirname "$metrics")
      (($(wc -l <"$metrics") - 1 >= target)) && has_checkpoint "$run_dir" && { ready=true; break; }
    fi
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.01
  done
  $ready && sleep "$jitter"
  if ! $ready || ! kill -9 "$pid" 2>/dev/null; then
    wait "$pid" 2>/dev/null || true
    local why=""
    # a run checkpoints at its end too: one checkpoint in all means none to resume from
    (($(grep -c '^.*checkpoint  step' "$run_dir/log.txt" 2>/dev/null || true) <= 1)) &&
      why=" (it wrote no checkpoint before its end: nothing to resume from)"
    echo "attempt at row $target + ${jitter}s: the run finished before the kill$why"
    return 1
  fi
}
killed=false
for _ in 1 2 3; do
  if attempt; then killed=true; break; fi
done
if ! $killed; then
  echo "three attempts all finished before the kill; lengthen the budget"; exit 1
fi
wait "$pid" 2>/dev/null || true
killed_rows=$(($(wc -l <"$run_dir/metrics.csv") - 1))
echo "killed at row $target + ${jitter}s, with $killed_rows of $rows_total metrics rows written"

"$xplore" resume "$run_dir" >"$work/resume.log"
line=$(grep -m1 '^resume' "$work/resume.log" || true)
echo "$line"
[[ $line =~ \(step\ ([0-9]+)\) ]] && ((BASH_REMATCH[1] > 0)) ||
  { echo "the resume restored no checkpoint: $line"; exit 1; }
strip() { cut -d, -f1-4,7- "$1"; }  # drop wall_time_s and steps_per_s
if diff <(strip "$reference") <(strip "$run_dir/metrics.csv") >"$work/diff.txt"; then
  echo "resumed run: metrics.csv identical to the uninterrupted run ($(($(wc -l <"$reference") - 1)) rows)"
else
  echo "resumed run differs from the uninterrupted run:"; cat "$work/diff.txt"; exit 1
fi
