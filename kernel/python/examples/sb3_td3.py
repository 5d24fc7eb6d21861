# SPDX-License-Identifier: MIT
"""Stable-Baselines3's TD3 trains on an Xplore env (pip install stable-baselines3)."""
import sys

from stable_baselines3 import TD3
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

import xplore

steps = int(sys.argv[1]) if len(sys.argv) > 1 else 10000
env = Monitor(xplore.make("classic/Pendulum-v1"))
model = TD3("MlpPolicy", env, learning_starts=1000, seed=1, verbose=0)
model.learn(total_timesteps=steps)
mean, std = evaluate_policy(model, env, n_eval_episodes=10)
print(f"TD3 after {steps} steps on classic/Pendulum-v1: return {mean:.1f} +/- {std:.1f}")
