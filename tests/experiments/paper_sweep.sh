#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A paper sweep at a tiny budget, so its file cannot rot: the real sweep file (its
# variants, axes and settings) with one seed and every run cut to a few dozen steps; every
# run must finish, and the sweep folder must plot. Extra arguments shrink the learner.
#   paper_sweep.sh XPLORE SWEEP WORK_DIR [--set learner.KEY=VALUE ...]
set -euo pipefail
xplore=$1 sweep=$2 work=$3
shift 3
rm -rf "$work" && mkdir -p "$work"
tiny=(--set trainer.total_steps=60 --set trainer.warmup_steps=30 --set trainer.eval_every=60
      --set trainer.eval_episodes=1 --set trainer.batch_size=16 --set trainer.replay_capacity=1000
      --set trainer.checkpoint_every=0 --set trainer.progress=false --set env.max_episode_steps=50 "$@")
"$xplore" sweep "$sweep" --output "$work" --seeds 1 --jobs 2 "${tiny[@]}" >"$work/sweep.txt" 2>&1 ||
  { cat "$work/sweep.txt"; echo "FAIL: the sweep did not finish"; exit 1; }
summary=$(grep -E "^sweep .* runs:" "$work/sweep.txt")
echo "$summary"
total=$(echo "$summary" | awk '{ print $3 }')
[[ $summary == *" $total done"* ]] || { cat "$work/sweep.txt"; echo "FAIL: not every run is done"; exit 1; }
dir=$(find "$work" -mindepth 1 -maxdepth 1 -type d | head -n 1)
"$xplore" plot "$dir" -o "$work/fig.png" >/dev/null && [[ -s $work/fig.png ]] || { echo "FAIL: plot"; exit 1; }
echo "all $total runs done; plotted $work/fig.png"
