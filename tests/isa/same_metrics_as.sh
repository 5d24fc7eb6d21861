#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A refactoring changed no number: runs 17 short manifests (TD3-CEM, TD3, QXplore and its
# ablations, RND, DORA, DDQN; classic, MinAtar, MuJoCo and Bullet envs) with an older
# build's xplore and with this one, and compares each pair's metrics.csv (wall-clock
# columns aside) and resolved manifest (its timestamp line aside). Prints one line per
# run and exits 1 if any metrics differ. A few minutes on 2 cores.
#   tests/isa/same_metrics_as.sh OLD_XPLORE [NEW_XPLORE] [WORK_DIR]
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$here/../../experiments
old=${1:?usage: $0 OLD_XPLORE [NEW_XPLORE] [WORK_DIR]}
new=${2:-$here/../../build/bin/xplore}
work=${3:-$(mktemp -d)}
rm -rf "$work" && mkdir -p "$work"
status=0
cmp_run() {
  local name=$1 manifest=$2
  shift 2
  for side in old new; do
    "${!side}" run "$manifest" --set run.output="$work/$side/$name" --set trainer.progress=false "$@" \
      >"$work/$side.$name.log" 2>&1 || { echo "$name: the $side build failed ($work/$side.$name.log)"; status=1; return; }
  done
  local a b ma mb
  a=$(find "$work/old/$name" -name metrics.csv) b=$(find "$work/new/$name" -name metrics.csv)
  ma=$(find "$work/old/$name" -name manifest.resolved.toml) mb=$(find "$work/new/$name" -name manifest.resolved.toml)
  local ha hb
  ha=$(cut -d, -f1-4,7- "$a" | sha256sum | cut -c1-16) hb=$(cut -d, -f1-4,7- "$b" | sha256sum | cut -c1-16)
  local manifest_state=same
  diff -q <(grep -v '^# Resolved by\|output' "$ma") <(grep -v '^# Resolved by\|output' "$mb") >/dev/null ||
    manifest_state="different ($(diff <(grep -v '^# Resolved by\|output' "$ma") <(grep -v '^# Resolved by\|output' "$mb") | grep -c '^[<>]') lines)"
  [[ $ha == "$hb" ]] || status=1
  echo "$name: $(($(wc -l <"$a") - 1)) rows, metrics $([[ $ha == "$hb" ]] && echo "the same ($ha)" || echo "DIFFER ($ha vs $hb)"), resolved manifest $manifest_state"
}
steps() { echo --set trainer.total_steps="$1" --set trainer.eval_every=1000; }
small_cheetah=(--set trainer.total_steps=1000 --set trainer.eval_every=1000 --set trainer.warmup_steps=500 --set learner.hidden=64)
cmp_run qxplore_gaussian "$src/qxplore/mountain_car_qxplore.toml" $(steps 3000)
cmp_run qxplore_uniform "$src/qxplore/mountain_car_qxplore.toml" $(steps 3000) --set 'explorer.noise="uniform"' \
  --set explorer.epsilon=0.5 --set explorer.epsilon_final=0.1 --set explorer.decay_steps=2000
cmp_run qxplore_single_policy "$src/qxplore/mountain_car_qxplore.toml" $(steps 3000) --set explorer.single_policy=true
cmp_run qxplore_rnd_ablation "$src/qxplore/mountain_car_qxplore.toml" $(steps 2000) --set 'explorer.reward="rnd"' \
  --set explorer.rnd_hidden=32 --set explorer.rnd_output=32
cmp_run qxplore_reward_prediction "$src/qxplore/mountain_car_qxplore.toml" $(steps 2000) --set 'explorer.reward="reward_prediction"'
cmp_run qxplore_ddqn_deep_sea "$src/deep_sea/deep_sea_qxplore.toml" $(steps 4000)
cmp_run rnd_deep_sea "$src/deep_sea/deep_sea_rnd.toml" $(steps 4000)
cmp_run dora_deep_sea "$src/deep_sea/deep_sea_rnd.toml" $(steps 4000) --set 'explorer={ id = "dora-v1" }'
cmp_run eps_pendulum "$src/pendulum_td3_cem.toml" $(steps 2000)
cmp_run td3_actor_pendulum "$src/bench/pendulum_td3_rltools.toml" $(steps 2000)
cmp_run ddqn_cartpole "$src/ddqn/cartpole.toml" $(steps 3000)
cmp_run ddqn_minatar_breakout "$src/minatar/breakout_ddqn.toml" $(steps 3000)
cmp_run ddqn_minatar_asterix "$src/minatar/breakout_ddqn.toml" --set 'env={ id = "minatar/Asterix-v1" }' $(steps 2000)
cmp_run td3_cem_mujoco_half_cheetah "$src/mujoco/half_cheetah_td3_cem.toml" "${small_cheetah[@]}"
cmp_run td3_cem_mujoco_sparse_vime "$src/mujoco/half_cheetah_td3_cem.toml" --set 'env={ id = "mujoco/SparseHalfCheetah-v2" }' "${small_cheetah[@]}"
cmp_run td3_cem_mujoco_fetch_push "$src/mujoco/fetch_push_td3_cem.toml" "${small_cheetah[@]}"
cmp_run td3_cem_bullet_half_cheetah "$src/mujoco/half_cheetah_td3_cem.toml" --set 'env={ id = "bullet/HalfCheetah-v2" }' "${small_cheetah[@]}"
exit "$status"
