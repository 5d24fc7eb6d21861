# SPDX-License-Identifier: MIT
"""Gymnasium envs defined outside any registry, for gymnasium/Env-v0's entry_point: a
1-D walk to a goal that can be told to raise at a given step, and one with a Dict
observation."""
import gymnasium
import numpy as np


class Walk(gymnasium.Env):
    """Moves x by the action (in [-1, 1]); reward -|x - 5|; terminates within 0.5 of 5. A
    step's info has is_success and x (reset's has neither)."""

    def __init__(self, fail_at: int = 0, start: float = 0.0):
        self.observation_space = gymnasium.spaces.Box(-10.0, 10.0, shape=(1,), dtype=np.float32)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.fail_at, self.start = fail_at, start
        self.x, self.t = start, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x = self.start + float(self.np_random.uniform(-0.1, 0.1))
        self.t = 0
        return np.array([self.x], np.float32), {}

    def step(self, action):
        self.t += 1
        if self.t == self.fail_at:
            raise ValueError(f"the walk was told to fail at step {self.t}")
        self.x = float(np.clip(self.x + float(np.asarray(action).reshape(-1)[0]), -10, 10))
        done = abs(self.x - 5.0) < 0.5
        return np.array([self.x], np.float32), -abs(self.x - 5.0), done, False, {"is_success": done, "x": self.x}


class DictWalk(Walk):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.observation_space = gymnasium.spaces.Dict(
            {"x": gymnasium.spaces.Box(-10.0, 10.0, shape=(1,), dtype=np.float32),
             "goal": gymnasium.spaces.Box(-10.0, 10.0, shape=(1,), dtype=np.float32)})

    def _obs(self, x):
        return {"x": x, "goal": np.array([5.0], np.float32)}

    def reset(self, **kwargs):
        x, info = super().reset(**kwargs)
        return self._obs(x), info

    def step(self, action):
        x, *rest = super().step(action)
        return (self._obs(x), *rest)
