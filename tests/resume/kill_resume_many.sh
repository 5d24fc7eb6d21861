#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Kills a run with SIGKILL several times at random moments, resuming it after each kill
# with the thread count alternating between 1 and 2, and checks that the finished run's
# metrics.csv equals an uninterrupted 1-thread run's (wall-clock columns aside): exact
# resume, as often as a cluster's preemptions need, at either thread count.
#   kill_resume_many.sh XPLORE MANIFEST WORK_DIR KILLS [--set k=v ...]
set -euo pipefail
xplore=$1 manifest=$2 work=$3 kills=$4
shift 4
rm -rf "$work" && mkdir -p "$work"
common=(--set trainer.progress=false "$@")
fail() { echo "FAIL: $*"; exit 1; }
strip() { cut -d, -f1-4,7- "$1"; }  # drop wall_time_s and steps_per_s

started=$(date +%s.%N)
"$xplore" run "$manifest" --set run.output="$work/reference" --set run.threads=1 "${common[@]}" >"$work/reference.log" ||
  { cat "$work/reference.log"; fail "the reference run failed"; }
reference=$(find "$work/reference" -name metrics.csv)
rows_total=$(($(wc -l <"$reference") - 1))
((rows_total >= 6)) || fail "the reference run has $rows_total metrics rows; give it at least 6"
# the time between two metrics rows on this machine (at most 0.2 s): a kill lands a random
# fraction of it after its row, so however fast the machine, a session still has rows
# left to kill in (a fixed 0.2 s let a fast machine finish the run inside the delay)
row_time=$(awk -v t0="$started" -v t1="$(date +%s.%N)" -v n="$rows_total" \
  'BEGIN { t = (t1 - t0) / n; printf "%.4f", t < 0.2 ? t : 0.2 }')

# rows_of DIR: metrics rows written so far (0 before the file exists)
rows_of() { if [[ -f $1/metrics.csv ]]; then echo $(($(wc -l <"$1/metrics.csv") - 1)); else echo 0; fi; }
has_checkpoint() { compgen -G "$1/checkpoints/*.ckpt" >/dev/null; }

run_dir=""
session=0
killed=0
finished=false
# a session: start (or resume) the run, wait for a random later metrics row (and for a
# checkpoint to exist, so every resume has something to restore) plus a random fraction
# of a row's time, kill it; stop killing once a session finishes first
while ((killed < kills)); do
  threads=$((1 + session % 2))
  session=$((session + 1))
  if [[ -z $run_dir ]]; then
    "$xplore" run "$manifest" --set run.output="$work/killed" --set run.threads=$threads "${common[@]}" \
      >"$work/session$session.log" 2>&1 &
  else
    "$xplore" resume "$run_dir" --set run.threads=$threads >"$work/session$session.log" 2>&1 &
  fi
  pid=$!
  before=$( [[ -n $run_dir ]] && rows_of "$run_dir" || echo 0 )
  target=$((before + 1 + RANDOM % 3))
  jitter=$(awk -v r="$RANDOM" -v t="$row_time" 'BEGIN { printf "%.3f", (r % 1000) / 1000.0 * t }')
  for _ in $(seq 1 6000); do
    if [[ -z $run_dir ]]; then
      metrics=$(find "$work/killed" -name metrics.csv 2>/dev/null | head -n 1 || true)
      [[ -n $metrics ]] && run_dir=$(dirname "$metrics")
    fi
    [[ -n $run_dir ]] && (($(rows_of "$run_dir") >= target)) && has_checkpoint "$run_dir" && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.01
  done
  sleep "$jitter"
  if kill -9 "$pid" 2>/dev/null; then
    wait "$pid" 2>/dev/null || true
    killed=$((killed + 1))
    echo "session $session ($threads thread(s)): killed at row $target + ${jitter}s, $(rows_of "$run_dir") of $rows_total rows written"
  else
    wait "$pid" || { cat "$work/session$session.log"; fail "session $session ended with an error"; }
    finished=true
    echo "session $session ($threads thread(s)): finished before the kill landed"
    break
  fi
done
if ! $finished; then
  threads=$((1 + session % 2))
  "$xplore" resume "$run_dir" --set run.threads=$threads >"$work/last.log" 2>&1 || { cat "$work/last.log"; fail "the last resume failed"; }
  echo "last session ($threads thread(s)): $(grep -m1 '^resume' "$work/last.log")"
fi
((killed >= 2)) || fail "only $killed kills landed; lengthen the run"
# every kill was followed by a resume, and each must have restored a checkpoint: a resume
# from step 0 would make the comparison below pass without testing a restore
restored=$(cat "$work"/session*.log "$work"/last.log 2>/dev/null | grep -c '^resume .*(step [1-9][0-9]*)' || true)
((restored >= killed)) || fail "$killed kills but only $restored resumes restored a checkpoint"
sessions=$(grep -c '^session: ' "$run_dir/log.txt")
if diff <(strip "$reference") <(strip "$run_dir/metrics.csv") >"$work/diff.txt"; then
  echo "ok: killed $killed times, $sessions sessions at 1 and 2 threads; metrics.csv identical to the uninterrupted run ($rows_total rows)"
else
  echo "the resumed run differs from the uninterrupted run:"; cat "$work/diff.txt"; exit 1
fi
