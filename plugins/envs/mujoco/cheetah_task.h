// SPDX-License-Identifier: MIT
// The cheetah tasks apart from any physics engine: which task, and the parameters a
// manifest sets for it, shared by the MuJoCo cheetah and the Bullet one (beside
// cheetah_rewards.h, their rewards). Each engine adds its own model_dir parameter.
#pragma once

#include <cstdint>

#include "xplore/params.h"

namespace xplore::mujoco {

enum class CheetahTask { run, sparse, local_max_escape };

// The task's parameters, in this order: max_episode_steps, reset_noise_scale, and for
// SparseHalfCheetah goal_x and symmetric.
inline void add_cheetah_task_params(ParamSchema& s, CheetahTask task) {
  const std::int64_t default_steps = task == CheetahTask::run ? 1000 : 500;
  s.add_int("max_episode_steps", default_steps, "steps after which the episode is truncated").at_least(1);
  s.add_real("reset_noise_scale", 0.1,
             "start noise: qpos + U(-scale, scale), qvel + scale * N(0, 1) (Gym's 0.1)")
      .range(0.0, 10.0);
  if (task == CheetahTask::sparse) {
    s.add_real("goal_x", 5.0, "the reward is 1 while x (the torso's; VIME's timing: the centre of mass's) is strictly beyond this").range(0.0, 1000.0);
    s.add_bool("symmetric", false, "reward |x| > goal_x (the EMI code's rule) instead of x > goal_x");
  }
}

// Reads those parameters (validated against add_cheetah_task_params) into an engine's
// Config, which has members task, max_episode_steps, reset_noise_scale, goal_x, symmetric.
template <typename Config>
void read_cheetah_task_params(CheetahTask task, const Params& p, Config& c) {
  c.task = task;
  c.max_episode_steps = static_cast<int>(p.get_int("max_episode_steps"));
  c.reset_noise_scale = p.get_real("reset_noise_scale");
  if (task == CheetahTask::sparse) {
    c.goal_x = p.get_real("goal_x");
    c.symmetric = p.get_bool("symmetric");
  }
}

}  // namespace xplore::mujoco
