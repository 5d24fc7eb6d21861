#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The RLtools-settings TD3 manifest (experiments/bench/pendulum_td3_rltools.toml, the speed
# check of issue 6) runs end to end, and what it writes is sane; no timing is asserted
# (tests/bench/pendulum_td3_speed.sh measures the speed):
#   pendulum_td3_rltools.sh XPLORE MANIFEST WORK_DIR [--set k=v ...]
# With eval_every = 0 the run writes one metrics row, at its last step, whose evaluation
# columns are empty: the check reads the step and episode counts, the training return
# and the learner's and explorer's metrics from it.
set -euo pipefail
xplore=$1 manifest=$2 work=$3
shift 3
rm -rf "$work"
"$xplore" run "$manifest" --set run.output="$work" --set trainer.progress=false "$@" > "$work.log" 2>&1 \
  || { echo "the run failed:"; tail -n 20 "$work.log"; exit 1; }
tail -n 4 "$work.log"
grep -q "no evaluation (trainer.eval_every = 0)" "$work.log" || { echo "the run says nothing of skipping the evaluation"; exit 1; }
run=$(find "$work" -name metrics.csv -printf '%h\n' | head -n 1)
[ -n "$run" ] || { echo "no metrics.csv under $work"; exit 1; }
grep -q "^end  step 10000 " "$run/log.txt" || { echo "log.txt has no end line at step 10000"; exit 1; }
[ ! -d "$run/checkpoints" ] || { echo "checkpoint_every = 0, but $run/checkpoints exists"; exit 1; }
awk -F, '
  # a column of the last row, which must exist; num() also requires a finite number
  function cell(name) { if (!(name in col)) { print "metrics.csv has no column " name; exit 1 } return f[col[name]] }
  function num(name,   v) {
    v = cell(name)
    if (v !~ /^-?[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?$/) { print name " is not a finite number: \"" v "\""; exit 1 }
    return v + 0
  }
  NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  { rows++; last = $0 }
  END {
    if (rows != 1) { print "expected one metrics row (eval_every = 0), found " rows + 0; exit 1 }
    split(last, f, ",")
    step = num("step"); env_steps = num("env_steps"); episodes = num("episodes"); rate = num("steps_per_s")
    ret = num("train_return"); loss = num("learner/critic_loss"); actor = num("learner/actor_loss")
    q = num("learner/q_mean"); sigma = num("explorer/sigma"); random = num("explorer/random_fraction")
    if (cell("eval_return") != "") { print "eval_return is \"" cell("eval_return") "\" though nothing was evaluated"; exit 1 }
    printf "step %d  env_steps %d  episodes %d  train_return %.1f  critic_loss %.3g  actor_loss %.3g  q_mean %.3g  sigma %g  random_fraction %g  (%.0f steps/s, not asserted)\n", step, env_steps, episodes, ret, loss, actor, q, sigma, random, rate
    # 10000 steps of 200-step episodes; a Pendulum return lies in [-16.3 x 200, 0]
    if (step != 10000 || env_steps != 10000) { print "the run did not take 10000 steps"; exit 1 }
    if (episodes != 50) { print "expected 50 episodes of 200 steps, found " episodes; exit 1 }
    if (!(ret <= 0 && ret >= -3300)) { print "train_return " ret " is outside the range of Pendulum returns"; exit 1 }
    if (!(loss >= 0 && loss < 1e4)) { print "critic_loss " loss " is not a sane MSE"; exit 1 }
    if (!(q > -1000 && q <= 10)) { print "q_mean " q " is not a sane Q value (rewards are <= 0, gamma 0.99)"; exit 1 }
    if (sigma != 0.1 || random != 0) { print "the explorer did not add plain Gaussian noise of 0.1 on every step"; exit 1 }
    if (!(rate > 0)) { print "steps_per_s is not positive"; exit 1 }
  }' "$run/metrics.csv"
echo "ok: $run"
