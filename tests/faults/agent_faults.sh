#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Faults of learners and explorers, injected by a test plugin (faulty_agents.cc): an
# exception from act, update, td_error, make_batch, observe and save, a non-finite action,
# TD error, batch reward and loss, a factory that hangs; and two actors of one name, which
# must be refused before any run folder exists. Each faulty run must stop with exit 1
# and an error naming the plugin, its file, the component that made the fault, the call
# and the step; keep the error in log.txt and its checkpoints as they were; and `xplore
# resume` without the fault must reach the same metrics as a run that never failed.
#   agent_faults.sh XPLORE PLUGIN_DIR MANIFEST WORK_DIR
set -euo pipefail
xplore=$1 plugins=$2 manifest=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
strip() { cut -d, -f1-4,7- "$1"; }  # drop wall_time_s and steps_per_s
learner="plugin 'faulty_agents' ($plugins/xplore_faulty_agents.so), learner 'fault/FaultyLearner-v0'"
explorer="plugin 'faulty_agents' ($plugins/xplore_faulty_agents.so), explorer 'fault/FaultyExplorer-v0'"

# the run that never failed
"$xplore" run "$manifest" --plugin-path "$plugins" --set run.output="$work/clean" >"$work/clean.log" 2>&1 ||
  { cat "$work/clean.log"; fail "the clean run failed"; }
clean=$work/clean/agents/seed1
matrix=""

# fault SECTION FAULT WHO EXPECTED [LAST_CHECKPOINT]: inject, check the message, the log,
# the checkpoints, then resume without the fault and compare with the clean run
fault() {
  local section=$1 name=$2 who=$3 expected=$4 last=${5:-200}
  local out=$work/$section-$name dir=$work/$section-$name/agents/seed1
  set +e
  "$xplore" run "$manifest" --plugin-path "$plugins" --set run.output="$out" --set "$section.fault=$name" \
    >"$out.log" 2>&1
  local code=$?
  set -e
  [[ $code == 1 ]] || { cat "$out.log"; fail "$section $name: exit $code, expected 1"; }
  local message
  message=$(grep -m1 '^error: ' "$out.log") || { cat "$out.log"; fail "$section $name: no error line"; }
  [[ $message == "error: $who: "* ]] || fail "$section $name: the error does not begin by naming ${who%%,*}: $message"
  grep -qF -- "$expected" <<<"$message" || fail "$section $name: expected '$expected' in: $message"
  grep -qF -- "error: $who" "$dir/log.txt" || fail "$section $name: log.txt does not keep the error"
  # the checkpoints written before the fault, and nothing else (they hold wall-clock
  # seconds, so they are not byte-equal to the clean run's: the resume below checks them)
  local kept
  kept=$(ls "$dir/checkpoints" | tr '\n' ' ')
  [[ $kept == "step-000000000$((last - 100)).ckpt step-000000000$last.ckpt " ]] ||
    fail "$section $name: checkpoints '$kept', expected those of steps $((last - 100)) and $last"
  "$xplore" resume "$dir" --plugin-path "$plugins" --set "$section.fault=none" >"$out.resume.log" 2>&1 ||
    { cat "$out.resume.log"; fail "$section $name: resume failed"; }
  [[ "$(strip "$dir/metrics.csv")" == "$(strip "$clean/metrics.csv")" ]] ||
    { diff <(strip "$dir/metrics.csv") <(strip "$clean/metrics.csv"); fail "$section $name: resumed metrics differ"; }
  matrix+="$(printf '%-9s %-17s -> %s' "$section" "$name" "${message#error: }")"$'\n'
}

fault learner act_throw "$learner" "act failed at step 251: injected fault: act_throw"
fault learner act_nan "$learner" "act gave a non-finite action[0] nan at step 251"
fault learner update_throw "$learner" "update failed at step 250: injected fault: update_throw"
fault learner td_error_throw "$learner" "td_error failed at step 250: injected fault: td_error_throw"
fault learner td_error_nan "$learner" "td_error gave a non-finite td_error[8] nan at step 250"
fault learner loss_nan "$learner" "reported a non-finite loss (nan) at step 300 after 100 updates since the previous evaluation"
fault learner save_throw "$learner" "save failed at step 300: injected fault: save_throw"
fault explorer act_throw "$explorer" "act failed at step 250: injected fault: act_throw"
fault explorer act_nan "$explorer" "act gave a non-finite action[0] nan at step 250"
fault explorer observe_throw "$explorer" "observe failed at step 250: injected fault: observe_throw"
fault explorer make_batch_throw "$explorer" "make_batch failed at step 250: injected fault: make_batch_throw"
fault explorer batch_inf_reward "$explorer" "make_batch gave a batch with a non-finite reward[3] inf at step 250; it was stopped before $learner trained on it"
fault explorer update_throw "$explorer" "update failed at step 250: injected fault: update_throw"
fault explorer save_throw "$explorer" "save failed at step 300: injected fault: save_throw"

# two actors of one name would write one metric column twice: refused before any run folder
set +e
"$xplore" run "$manifest" --plugin-path "$plugins" --set run.output="$work/alike" --set explorer.fault=actors_named_alike \
  >"$work/alike.log" 2>&1
code=$?
set -e
[[ $code == 1 ]] || { cat "$work/alike.log"; fail "explorer actors_named_alike: exit $code, expected 1"; }
grep -qF "error: $explorer: actor_name(1) is 'twin': expected a name of its own" "$work/alike.log" ||
  { cat "$work/alike.log"; fail "explorer actors_named_alike: message"; }
[[ ! -e $work/alike ]] || fail "explorer actors_named_alike: a run folder was left"
matrix+="$(printf '%-9s %-17s -> refused before any run folder' explorer actors_named_alike)"$'\n'

# factories that hang: stopped after run.factory_timeout_s, before any run folder exists
for section in learner explorer; do
  start=$SECONDS
  set +e
  "$xplore" run "$manifest" --plugin-path "$plugins" --set run.output="$work/hang-$section" \
    --set "$section.fault=hang_factory" --set "$section.hang_s=60" --set run.factory_timeout_s=1 >"$work/hang-$section.log" 2>&1
  code=$?
  set -e
  [[ $code == 1 ]] || fail "$section hang_factory: exit $code"
  grep -q "$section 'fault/Faulty[A-Za-z]*-v0': the factory did not return within 1 s" "$work/hang-$section.log" ||
    { cat "$work/hang-$section.log"; fail "$section hang_factory: message"; }
  ((SECONDS - start < 30)) || fail "$section hang_factory: took $((SECONDS - start)) s"
  [[ ! -e $work/hang-$section ]] || fail "$section hang_factory: a run folder was left"
  matrix+="$(printf '%-9s %-17s -> stopped after 1 s, no run folder' "$section" hang_factory)"$'\n'
done
printf '%s' "$matrix"
echo "17 learner and explorer faults: each named as its component's, checkpoints intact, resumed to the clean run's metrics"
