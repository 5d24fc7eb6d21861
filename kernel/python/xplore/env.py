# SPDX-License-Identifier: MIT
"""An Xplore env plugin's env as a gymnasium.Env.

The plugin steps in C++ and writes each observation straight into a new NumPy array (one
allocation, no copy), so an observation a caller keeps is never overwritten by the next
step. Parameters are checked against the env's schema as a manifest's are: a wrong key or
type is a ValueError naming it, with the keys the env knows.
"""
import json
import math
from typing import Any, Optional

import gymnasium
import numpy as np

from . import _core, plugins


def env_ids():
    """Every env id of the loaded plugins (first-party and XPLORE_PLUGIN_PATH's)."""
    plugins.load()
    return list(_core.env_ids())


def gymnasium_id(xplore_id: str) -> str:
    """The id Gymnasium knows an Xplore env by: ``classic/Pendulum-v1`` is
    ``xplore/classic-Pendulum-v1`` (Gymnasium's ids have one namespace)."""
    return "xplore/" + xplore_id.replace("/", "-")


def _toml(value: Any) -> str:
    """A Python value in the TOML syntax of ``--set key=value``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a TOML basic string
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{json.dumps(str(k))} = {_toml(v)}" for k, v in value.items()) + " }"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    raise TypeError(f"xplore: a parameter value of type {type(value).__name__} has no TOML form: {value!r}")


def _space(kind, low, high, n, shape):
    if kind == "discrete":
        return gymnasium.spaces.Discrete(n)
    return gymnasium.spaces.Box(np.asarray(low, np.float32).reshape(shape), np.asarray(high, np.float32).reshape(shape),
                                dtype=np.float32)


class XploreEnv(gymnasium.Env):
    """An Xplore env. ``xplore_id`` is its Xplore id (``classic/Pendulum-v1``); keyword arguments
    are the env's parameters (``xplore plugins`` lists them). ``render_mode="rgb_array"``
    makes ``render()`` return a (height, width, 3) uint8 array for envs that draw."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, xplore_id: str, render_mode: Optional[str] = None, render_width: int = 480,
                 render_height: int = 480, **params):
        plugins.load()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"xplore: render_mode {render_mode!r}: expected one of {self.metadata['render_modes']}")
        self._native = _core.NativeEnv(xplore_id, [f"{key}={_toml(value)}" for key, value in params.items()])
        self.xplore_id = xplore_id
        self.render_mode = render_mode
        self._render_size = (int(render_width), int(render_height))
        obs_kind, low, high, n = self._native.observation_space
        self._obs_shape = tuple(self._native.observation_shape)
        self._obs_discrete = obs_kind == "discrete"
        self.observation_space = _space(obs_kind, low, high, n, self._obs_shape)
        act_kind, low, high, n = self._native.action_space
        self._act_discrete = act_kind == "discrete"
        self._act_dim = 1 if self._act_discrete else len(low)
        self.action_space = _space(act_kind, low, high, n, (self._act_dim,))
        self.max_episode_steps = self._native.max_episode_steps
        # (goal_dim, achieved_offset, desired_offset) where the env is a goal env
        self.goal_layout = self._native.goal
        # what the env measures over an episode beside its return ("x_max", ...): the
        # step that ends an episode puts them in info["episode_measures"]
        self.episode_measures = tuple(self._native.episode_measures)

    def _new_obs(self):
        return np.empty(self._obs_shape, np.float32)

    def _out(self, obs):
        return int(obs[0]) if self._obs_discrete else obs

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        obs = self._new_obs()
        self._native.reset(None if seed is None else int(seed), obs)
        return self._out(obs), {}

    def step(self, action):
        if self._act_discrete:
            a = np.array([int(action)], np.float32)
        else:
            a = np.ascontiguousarray(action, dtype=np.float32).reshape(-1)
        obs = self._new_obs()
        reward, terminated, truncated, success = self._native.step(a, obs)
        info = {} if math.isnan(success) else {"is_success": bool(success)}
        if (terminated or truncated) and self.episode_measures:
            info["episode_measures"] = dict(zip(self.episode_measures, self._native.measure_episode()))
        return self._out(obs), float(reward), bool(terminated), bool(truncated), info

    def measure_episode(self) -> dict:
        """The env's episode measures of the episode so far (since the last reset), by name."""
        return dict(zip(self.episode_measures, self._native.measure_episode()))

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("xplore: render() without a render_mode; make the env with render_mode='rgb_array'")
            return None
        drawn = self._native.render(*self._render_size)
        if drawn is None:
            raise NotImplementedError(f"xplore: {self._native.who} does not draw")
        width, height, rgb = drawn
        return np.frombuffer(rgb, np.uint8).reshape(height, width, 3)

    def compute_reward(self, achieved_goal, desired_goal, info=None):
        """Goal envs: the reward for these goals, one per row where given a batch."""
        achieved = np.asarray(achieved_goal, np.float32)
        desired = np.asarray(desired_goal, np.float32)
        if achieved.ndim == 1:
            return self._native.compute_reward(np.ascontiguousarray(achieved), np.ascontiguousarray(desired))
        return np.array([self._native.compute_reward(np.ascontiguousarray(a), np.ascontiguousarray(d))
                         for a, d in zip(achieved, desired)], np.float32)

    def close(self):
        self._native = None
        super().close()


def make(env_id: str, /, **params) -> XploreEnv:
    """Any Xplore env plugin's env as a gymnasium.Env: ``xplore.make("classic/Pendulum-v1")``.
    Takes the Xplore id or the Gymnasium one (``xplore/classic-Pendulum-v1``); keyword
    arguments are the env's parameters, plus ``render_mode``, ``render_width`` and
    ``render_height``."""
    if env_id.startswith("xplore/"):
        known = {gymnasium_id(i): i for i in env_ids()}
        env_id = known.get(env_id, env_id[len("xplore/"):])
    return XploreEnv(env_id, **params)
