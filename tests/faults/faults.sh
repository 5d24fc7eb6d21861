#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Plugin faults injected by a test plugin (faulty_env.cc): step throws, a NaN observation,
# an infinite reward, an observation that changes size, a NaN episode measure, a factory
# that hangs. Each run must stop with an error naming plugin, component and step, keep its
# log and its last checkpoint, and that checkpoint must resume; with trainer.on_nan =
# "skip-episode" a NaN costs one episode (a NaN measure only its measures) and the run goes on.
#   faults.sh XPLORE PLUGIN_DIR MANIFEST WORK_DIR
set -euo pipefail
xplore=$1 plugins=$2 manifest=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
injected=0

# run_fault NAME EXPECTED_MESSAGE [--set ...]: the run must fail naming the fault
run_fault() {
  local name=$1 expected=$2
  shift 2
  injected=$((injected + 1))
  local out=$work/$name
  set +e
  "$xplore" run "$manifest" --plugin-path "$plugins" --set run.output="$out" "$@" >"$out.log" 2>&1
  local code=$?
  set -e
  [[ $code == 1 ]] || { cat "$out.log"; fail "$name: exit $code, expected 1"; }
  grep -q "plugin 'faulty'" "$out.log" && grep -q "env 'fault/Faulty-v0'" "$out.log" ||
    { cat "$out.log"; fail "$name: the error does not name plugin and component"; }
  grep -q -- "$expected" "$out.log" || { cat "$out.log"; fail "$name: expected '$expected'"; }
  echo "$name: $(grep -m1 '^error' "$out.log" | cut -c1-200)"
}

# the run that never failed, which every resumed run must match
strip() { cut -d, -f1-4,7- "$1"; }  # drop wall_time_s and steps_per_s
"$xplore" run "$manifest" --plugin-path "$plugins" --set run.output="$work/clean" >"$work/clean.log" 2>&1 ||
  { cat "$work/clean.log"; fail "the clean run failed"; }

# resume_clean NAME: the run's newest checkpoint resumes to the end without the fault, to
# the clean run's metrics
resume_clean() {
  local dir=$work/$1/faulty/seed1
  grep -q "^.*error: " "$dir/log.txt" || fail "$1: the run's log.txt does not keep the error"
  ls "$dir/checkpoints/"step-000000000200.ckpt >/dev/null || fail "$1: the last checkpoint is gone"
  "$xplore" resume "$dir" --plugin-path "$plugins" --set env.fault=none >"$work/$1.resume.log" 2>&1 ||
    { cat "$work/$1.resume.log"; fail "$1: resume from the last checkpoint failed"; }
  local rows=$(($(wc -l <"$dir/metrics.csv") - 1))
  [[ $rows == 3 ]] || fail "$1: $rows metrics rows after resume, expected 3"
  [[ "$(strip "$dir/metrics.csv")" == "$(strip "$work/clean/faulty/seed1/metrics.csv")" ]] ||
    { diff <(strip "$dir/metrics.csv") <(strip "$work/clean/faulty/seed1/metrics.csv"); fail "$1: resumed metrics differ from the clean run's"; }
  echo "$1: resumed from step 200 to the end, the clean run's 3 metrics rows"
}

run_fault throw "step failed at step 250: injected fault: the simulator diverged" --set env.fault=throw
resume_clean throw
run_fault nan_observation "non-finite observation\[1\] nan at step 250" --set env.fault=nan_observation
resume_clean nan_observation
run_fault inf_reward "non-finite reward inf at step 250" --set env.fault=inf_reward
resume_clean inf_reward
run_fault grow_observation "observation size changed from 2 to 3 at step 251" --set env.fault=grow_observation
resume_clean grow_observation
run_fault nan_measure "non-finite episode measure x_max nan at step 250" --set env.fault=nan_measure
resume_clean nan_measure

# skip-episode: the NaN episode is dropped, the run finishes
injected=$((injected + 1))
"$xplore" run "$manifest" --plugin-path "$plugins" --set run.output="$work/skip" --set env.fault=nan_observation \
  --set trainer.on_nan=skip-episode >"$work/skip.log" 2>&1 || { cat "$work/skip.log"; fail "skip-episode: the run failed"; }
grep -q "skipped 1 episodes" "$work/skip.log" || fail "skip-episode: no count of skipped episodes"
grep -q "skipped an episode: .*observation\[1\] nan at step 250" "$work/skip/faulty/seed1/log.txt" || fail "skip-episode: log.txt"
echo "skip-episode: one episode dropped at step 250, the run finished"

# skip-episode and a NaN measure: the episode's measures are left out, its transitions kept
injected=$((injected + 1))
"$xplore" run "$manifest" --plugin-path "$plugins" --set run.output="$work/skip_measure" --set env.fault=nan_measure \
  --set trainer.on_nan=skip-episode >"$work/skip_measure.log" 2>&1 ||
  { cat "$work/skip_measure.log"; fail "skip-episode with a NaN measure: the run failed"; }
grep -q "left an episode out of the measures: .*episode measure x_max nan at step 250" \
  "$work/skip_measure/faulty/seed1/log.txt" || fail "skip-episode with a NaN measure: log.txt"
echo "skip-episode: a NaN measure left out at step 250, the run finished"

# a factory that hangs: stopped after run.factory_timeout_s, before any run folder exists
injected=$((injected + 1))
start=$SECONDS
set +e
"$xplore" run "$manifest" --plugin-path "$plugins" --set run.output="$work/hang" --set env.fault=hang_factory \
  --set env.hang_s=60 --set run.factory_timeout_s=1 >"$work/hang.log" 2>&1
code=$?
set -e
[[ $code == 1 ]] || fail "hang: exit $code"
grep -q "env 'fault/Faulty-v0': the factory did not return within 1 s" "$work/hang.log" || { cat "$work/hang.log"; fail "hang: message"; }
((SECONDS - start < 30)) || fail "hang: took $((SECONDS - start)) s"
[[ ! -e $work/hang ]] || fail "hang: a run folder was left"
echo "hang_factory: stopped after 1 s, no run folder"
echo "$injected faults injected, all reported; nothing lost"
