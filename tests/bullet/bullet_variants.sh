#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Every cheetah experiment manifest (experiments/mujoco/*cheetah*.toml, *local_max*.toml and
# their ci/ variants) runs with its env id switched from mujoco/ to bullet/: the ci/ variants
# as they are, the long ones cut to a few dozen steps. Every run must finish and write an
# evaluation row.
#   bullet_variants.sh XPLORE EXPERIMENTS_DIR WORK_DIR
set -euo pipefail
xplore=$1 experiments=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
tiny=(--set trainer.total_steps=60 --set trainer.warmup_steps=30 --set trainer.eval_every=60
      --set trainer.eval_episodes=1 --set trainer.batch_size=16 --set trainer.replay_capacity=1000
      --set trainer.checkpoint_every=0 --set env.max_episode_steps=50
      --set learner.hidden=16 --set learner.cem_samples=8 --set learner.cem_elites=2)
shopt -s nullglob
count=0
for manifest in "$experiments"/mujoco/ci/*cheetah*.toml "$experiments"/mujoco/ci/*local_max*.toml \
                "$experiments"/mujoco/*cheetah*.toml "$experiments"/mujoco/*local_max*.toml; do
  id=$(sed -n 's/^id = "\(mujoco\/[A-Za-z]*-v[0-9]*\)".*/\1/p' "$manifest" | head -n 1)
  [[ -n $id ]] || { echo "FAIL: no mujoco env id in $manifest"; exit 1; }
  bullet_id=bullet/${id#mujoco/}
  extra=()
  # (matched below the experiments folder: a checkout whose own path holds a ci/ folder,
  # such as a clone in /tmp/ci, ran the full 300k-step manifests)
  [[ ${manifest#"$experiments"/} == mujoco/ci/* ]] || extra=("${tiny[@]}")
  name=$(basename "$(dirname "$manifest")")_$(basename "$manifest" .toml)
  log=$work/$name.log
  if ! "$xplore" run "$manifest" --force --set trainer.progress=false --set run.output="$work/runs" \
       --set run.name="$name" --set env.id="$bullet_id" "${extra[@]}" >"$log" 2>&1; then
    cat "$log"
    echo "FAIL: $manifest with env.id=$bullet_id"
    exit 1
  fi
  metrics=$work/runs/$name/seed1/metrics.csv
  [[ $(wc -l <"$metrics") -ge 2 ]] || { echo "FAIL: $manifest wrote no evaluation row"; exit 1; }
  grep -q "$bullet_id" "$work/runs/$name/seed1/manifest.resolved.toml" ||
    { echo "FAIL: $manifest did not run on $bullet_id"; exit 1; }
  echo "ok: $manifest on $bullet_id ($(tail -n 1 "$metrics" | cut -d, -f1-8))"
  count=$((count + 1))
done
[[ $count -ge 6 ]] || { echo "FAIL: expected at least 6 manifests, found $count"; exit 1; }
echo "all $count cheetah manifests ran on bullet/"
