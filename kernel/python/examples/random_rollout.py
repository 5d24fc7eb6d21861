# SPDX-License-Identifier: MIT
"""An Xplore env as a Gymnasium env: a random policy's episode on the MuJoCo sparse cheetah."""
import gymnasium

import xplore  # registers every Xplore env with Gymnasium

env = gymnasium.make("xplore/mujoco-SparseHalfCheetah-v2")
obs, info = env.reset(seed=0)
total, steps = 0.0, 0
while True:
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    total, steps = total + reward, steps + 1
    if terminated or truncated:
        break
print(f"{steps} steps, return {total:.1f}")
