// SPDX-License-Identifier: MIT
// The cheetah tasks apart from any physics engine: which task, and the parameters a
// manifest sets for it, shared by the MuJoCo cheetah and the Bullet one (beside
// cheetah_rewards.h, their rewards). Each engine adds its own model_dir parameter.
#pragma once

#include "xplore/config_schema.h"

namespace xplore::mujoco {

enum class CheetahTask { run, sparse, local_max_escape };

// The task's parameters, in this order: max_episode_steps, reset_noise_scale, and for
// SparseHalfCheetah goal_x and symmetric, bound to an engine's Config, which has members
// task, max_episode_steps, reset_noise_scale, goal_x and symmetric. The defaults are the
// Config's, but for the task itself and its episode length (run: 1000, the others: 500).
template <typename Config>
ConfigSchema<Config> cheetah_task_schema(CheetahTask task) {
  Config defaults;
  defaults.task = task;
  defaults.max_episode_steps = task == CheetahTask::run ? 1000 : 500;
  ConfigSchema<Config> s(defaults);
  s.add("max_episode_steps", &Config::max_episode_steps, "steps after which the episode is truncated").at_least(1);
  s.add("reset_noise_scale", &Config::reset_noise_scale,
        "start noise: qpos + U(-scale, scale), qvel + scale * N(0, 1) (Gym's 0.1)")
      .range(0.0, 10.0);
  if (task == CheetahTask::sparse) {
    s.add("goal_x", &Config::goal_x,
          "the reward is 1 while x (the torso's; VIME's timing: the centre of mass's) is strictly beyond this")
        .range(0.0, 1000.0);
    s.add("symmetric", &Config::symmetric, "reward |x| > goal_x (the EMI code's rule) instead of x > goal_x");
  }
  return s;
}

}  // namespace xplore::mujoco
