#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The conformance suites fail what they should (issue 17, item 6): `xplore check` on the
# fault plugins passes their env, learner and explorer as they are, and fails each with a
# fault that only a conformance suite can see, naming the test that caught it:
#   conformance_catches.sh XPLORE FAULT_PLUGIN_DIR WORK_DIR
set -uo pipefail
xplore=$1 plugins=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
failures=0
# expect ID FAULT WANTED_STATUS [TEST_THAT_MUST_FAIL]
expect() {
  local id=$1 fault=$2 want=$3 test=${4:-}
  local out=$work/${id//\//_}_$fault.out
  local at=(--set at_step=1)
  [[ $id == */Faulty-v0 ]] || at+=(--set warmup_steps=0)
  "$xplore" check "$id" --plugin-path "$plugins" --set fault="$fault" "${at[@]}" >"$out" 2>&1
  local got=$?
  if ((got != want)); then
    echo "FAIL $id with fault=$fault: exit $got, wanted $want"; tail -n 20 "$out"; failures=$((failures + 1)); return
  fi
  if [[ -n $test ]] && ! grep -E "^FAIL .*$test" "$out" >/dev/null; then
    echo "FAIL $id with fault=$fault: failed, but not in $test"; grep '^FAIL' "$out"; failures=$((failures + 1)); return
  fi
  echo "ok   $id with fault=$fault: exit $got${test:+, caught by $test} ($(tail -n 1 "$out"))"
}
# random actions end every episode early, so only the constant ones reach the limit
expect fault/Faulty-v0 none 0
expect fault/Faulty-v0 jittery_terminates_never_truncates 1 truncates_at_the_limit
expect fault/Faulty-v0 measure_not_saved 1 saved_state_continues_identically
expect fault/FaultyLearner-v0 none 0
expect fault/FaultyLearner-v0 update_noop 1 update_learns_from_its_batches
expect fault/FaultyLearner-v0 td_error_bootstraps_terminal 1 td_error_at_terminal_transitions_is_q_minus_reward
expect fault/FaultyExplorer-v0 none 0
expect fault/FaultyExplorer-v0 make_batch_blank 1 make_batch_writes_every_row_from_the_streams
expect fault/FaultyExplorer-v0 actors_named_alike 1 actors_declared_and_actions_inside_space
((failures == 0)) || { echo "$failures case(s) judged wrongly"; exit 1; }
