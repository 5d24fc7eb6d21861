#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Sim-to-sim transfer: trains TD3-CEM on mujoco/HalfCheetah-v2 briefly (the ci/ manifest at
# 30k steps, checkpointed), then plays the trainer's evaluation episodes with the final
# policy in both engines (`xplore render --set env.id=...`) and prints the Bullet return
# over the MuJoCo return. Asserts only that training got anywhere (MuJoCo return > 100)
# and that the policy still runs forward in Bullet (return > 0).
#   transfer.sh XPLORE EXPERIMENTS_DIR WORK_DIR [STEPS]
set -euo pipefail
xplore=$1 experiments=$2 work=$3 steps=${4:-30000}
rm -rf "$work" && mkdir -p "$work"
"$xplore" run "$experiments/mujoco/ci/half_cheetah.toml" --force --set trainer.progress=false \
  --set run.output="$work" --set run.name=mujoco_trained --set trainer.total_steps="$steps" \
  --set trainer.warmup_steps=2000 --set trainer.eval_every="$steps" --set trainer.eval_episodes=2 \
  --set trainer.checkpoint_every="$steps" --set trainer.batch_size=64 --set trainer.replay_capacity=100000 \
  --set env.max_episode_steps=1000 --set learner.hidden=64 --set learner.layers=2 >"$work/train.log" 2>&1 ||
  { cat "$work/train.log"; echo "FAIL: training"; exit 1; }
run=$work/mujoco_trained/seed1
mean_return() {  # the mean of the "episode N  return R" lines of xplore render
  awk '/episode [0-9]+ +return/ { for (i = 1; i < NF; i++) if ($i == "return") { s += $(i + 1); n++ } } END { if (n == 0) exit 1; printf "%.1f", s / n }' "$1"
}
"$xplore" render "$run" -o "$work/mujoco.png" --frames 2 --episodes 2 >"$work/mujoco.txt" 2>&1 ||
  { cat "$work/mujoco.txt"; echo "FAIL: render in MuJoCo"; exit 1; }
"$xplore" render "$run" --set env.id=bullet/HalfCheetah-v2 -o "$work/bullet.png" --frames 2 --episodes 2 \
  >"$work/bullet.txt" 2>&1 || { cat "$work/bullet.txt"; echo "FAIL: render in Bullet"; exit 1; }
mujoco=$(mean_return "$work/mujoco.txt") bullet=$(mean_return "$work/bullet.txt")
ratio=$(awk -v b="$bullet" -v m="$mujoco" 'BEGIN { printf "%.3f", b / m }')
echo "policy trained $steps steps on mujoco/HalfCheetah-v2: evaluation return mujoco $mujoco, bullet $bullet; transfer ratio bullet/mujoco $ratio"
awk -v m="$mujoco" 'BEGIN { exit !(m > 100) }' || { echo "FAIL: the MuJoCo policy did not learn (return $mujoco)"; exit 1; }
awk -v b="$bullet" 'BEGIN { exit !(b > 0) }' || { echo "FAIL: the policy does not run forward in Bullet (return $bullet)"; exit 1; }
