# SPDX-License-Identifier: MIT
"""Every first-party env through xplore.make is a gymnasium.Env that Gymnasium's own
check_env passes, and gymnasium.make reaches it (wrappers included) by its xplore/ id."""
import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import xplore

FIRST_PARTY = ("classic/", "mujoco/", "bullet/", "minatar/")
IDS = [i for i in xplore.env_ids() if i.startswith(FIRST_PARTY)]


def test_every_first_party_plugin_is_there():
    plugins = {i.split("/")[0] for i in IDS}
    assert plugins == {"classic", "mujoco", "bullet", "minatar"}, IDS


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes(env_id):
    env = xplore.make(env_id)
    check_env(env, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_make_reaches_it(env_id):
    env = gymnasium.make(xplore.gymnasium_id(env_id))
    assert env.unwrapped.xplore_id == env_id
    obs, info = env.reset(seed=7)
    assert env.observation_space.contains(obs)
    again, _ = env.reset(seed=7)
    np.testing.assert_array_equal(obs, again)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs)
    assert isinstance(reward, float) and np.isfinite(reward)
    env.close()


def test_observations_are_new_arrays_and_image_envs_keep_their_shape():
    env = xplore.make("minatar/Breakout-v0")
    first, _ = env.reset(seed=1)
    assert first.ndim == 3 and first.shape[:2] == (10, 10) and first.dtype == np.float32
    kept = first.copy()
    second, *_ = env.step(0)
    np.testing.assert_array_equal(first, kept)  # the next step wrote a new array
    assert second is not first


def test_a_wrapper_of_gymnasium_runs_on_it():
    env = gymnasium.wrappers.RecordEpisodeStatistics(gymnasium.make("xplore/classic-Pendulum-v1"))
    env.reset(seed=1)
    for _ in range(200):
        *_, terminated, truncated, info = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    assert truncated and info["episode"]["l"] == 200


def test_goal_envs_say_is_success_and_compute_reward():
    env = xplore.make("mujoco/FetchPush-v1")
    obs, _ = env.reset(seed=3)
    goal_dim, achieved, desired = env.goal_layout
    obs, reward, *_, info = env.step(np.zeros(env.action_space.shape, np.float32))
    assert "is_success" in info and isinstance(info["is_success"], bool)
    recomputed = env.compute_reward(obs[achieved:achieved + goal_dim], obs[desired:desired + goal_dim])
    assert recomputed == pytest.approx(reward)
    batch = env.compute_reward(np.stack([obs[achieved:achieved + goal_dim]] * 2),
                               np.stack([obs[desired:desired + goal_dim]] * 2))
    assert batch.shape == (2,)


def test_the_step_that_ends_an_episode_carries_its_measures():
    env = xplore.make("classic/MountainCarContinuous-v0", max_episode_steps=30)
    assert env.episode_measures == ("x_max",)
    obs, _ = env.reset(seed=1)
    start = float(obs[0])
    highest = start
    for t in range(30):
        obs, *_, terminated, truncated, info = env.step(np.ones(1, np.float32))
        highest = max(highest, float(obs[0]))
        if t < 29:
            assert "episode_measures" not in info and not (terminated or truncated)
            assert env.measure_episode()["x_max"] == pytest.approx(highest, abs=1e-6)
    assert truncated and info["episode_measures"]["x_max"] == pytest.approx(highest, abs=1e-6)
    assert highest > start  # pushing right moved it
    fetch = xplore.make("mujoco/FetchPush-v1", max_episode_steps=2)
    fetch.reset(seed=3)
    *_, info = fetch.step(np.zeros(4, np.float32))
    assert "episode_measures" not in info
    *_, info = fetch.step(np.zeros(4, np.float32))
    assert set(info["episode_measures"]) == {"object_moved", "grip_object_min", "goal_distance", "object_dropped"}
    assert info["episode_measures"]["object_dropped"] == 0.0
    assert info["episode_measures"]["object_moved"] < 1e-3  # a still arm does not move the block
    assert xplore.make("classic/Pendulum-v1").episode_measures == ()


@pytest.mark.parametrize("env_id", ["mujoco/HalfCheetah-v2", "bullet/HalfCheetah-v2", "minatar/Breakout-v0"])
def test_render_returns_an_rgb_array(env_id):
    env = gymnasium.make(xplore.gymnasium_id(env_id), render_mode="rgb_array", render_width=64, render_height=48)
    env.reset(seed=1)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[0] > 0 and frame.shape[1] > 0 and frame.std() > 0  # a picture, not a blank
    env.close()


def test_bad_parameters_and_ids_are_value_errors_that_name_them():
    with pytest.raises(ValueError, match=r"unknown key 'gravty'.*known keys: g, max_episode_steps"):
        xplore.make("classic/Pendulum-v1", gravty=3.0)
    with pytest.raises(ValueError, match=r"did you mean 'classic/Pendulum-v1'"):
        xplore.make("classic/Pendulm-v1")
    with pytest.raises(ValueError, match=r"max_episode_steps"):
        xplore.make("classic/Pendulum-v1", max_episode_steps="long")


def test_parameters_reach_the_env():
    env = xplore.make("classic/Pendulum-v1", max_episode_steps=5)
    assert env.max_episode_steps == 5
    env.reset(seed=0)
    truncated = [env.step(np.zeros(1, np.float32))[3] for _ in range(5)]
    assert truncated == [False] * 4 + [True]


def test_misuse_names_the_env_and_the_step():
    env = xplore.make("classic/Pendulum-v1", max_episode_steps=2)
    with pytest.raises(ValueError, match=r"classic/Pendulum-v1.*action has 3 values, expected 1"):
        env.reset(seed=0)
        env.step(np.zeros(3, np.float32))
    with pytest.raises(ValueError, match=r"classic/Pendulum-v1'.*step 1: action\[0\] is not finite"):
        env.step(np.array([np.nan], np.float32))
    env.step(np.zeros(1, np.float32))
    env.step(np.zeros(1, np.float32))
    with pytest.raises(RuntimeError, match=r"plugin 'classic' \(.*xplore_classic.so\), env 'classic/Pendulum-v1': step 3: "):
        env.step(np.zeros(1, np.float32))
