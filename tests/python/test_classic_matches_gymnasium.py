# SPDX-License-Identifier: MIT
"""classic/ against Gymnasium's own classic-control envs: from the same state and the
same actions, the same observations, rewards and ends. MountainCarContinuous matches bit
for bit (its state is float32, as Gymnasium's is after the first step, under NumPy 2's
scalar rules) over whole episodes; Pendulum and CartPole keep float64 state in both, so
Gymnasium's state is set from Xplore's float32 observation before every step and the two
agree to float32 rounding (over a whole episode that rounding grows, as any chaotic
system's error does: 1e-5 by Pendulum's 300th step)."""
import gymnasium
import numpy as np
import pytest

import xplore


def rollout_pair(xplore_id, gym_id, set_gym_state, policy, episodes, seed=0, every_step=False):
    """Steps both envs side by side; yields (xplore step, gymnasium step) per step.
    `set_gym_state` sets Gymnasium's state from Xplore's observation at the start of each
    episode, and before every step with `every_step`."""
    x = xplore.make(xplore_id)
    g = gymnasium.make(gym_id).unwrapped
    rng = np.random.default_rng(seed)
    for episode in range(episodes):
        obs, _ = x.reset(seed=episode)
        g.reset(seed=episode)
        obs = set_gym_state(x, g, obs)
        for t in range(x.max_episode_steps):
            action = policy(rng, obs)
            xs = x.step(action)
            gs = g.step(action)
            yield xs, gs
            obs = xs[0]
            if every_step:
                set_gym_state(x, g, obs)
            # Gymnasium's envs leave truncation to the TimeLimit wrapper
            if xs[2] or xs[3]:
                break


def compare(pairs, atol):
    steps = 0
    for (ox, rx, tx, trx, _), (og, rg, tg, _, _) in pairs:
        np.testing.assert_allclose(ox, og, rtol=0, atol=atol, err_msg=f"observation at step {steps}")
        assert rx == pytest.approx(rg, rel=atol, abs=atol), f"reward at step {steps}"
        assert tx == tg, f"terminated at step {steps}"
        steps += 1
    return steps


def test_pendulum():
    def set_state(x, g, obs):
        g.state = np.array([np.arctan2(obs[1], obs[0]), obs[2]], np.float64)
        return obs
    policy = lambda rng, obs: rng.uniform(-2.5, 2.5, size=1).astype(np.float32)  # some clipped
    assert compare(rollout_pair("classic/Pendulum-v1", "Pendulum-v1", set_state, policy, 5, every_step=True),
                   atol=1e-5) == 1000


def test_cartpole():
    def set_state(x, g, obs):
        g.state = np.array(obs, np.float64)
        return obs
    policy = lambda rng, obs: int(rng.integers(2))
    steps = compare(rollout_pair("classic/CartPole-v1", "CartPole-v1", set_state, policy, 20, every_step=True),
                    atol=1e-5)
    assert steps > 200  # twenty episodes, each ended by the pole (terminated compared)


def test_mountain_car_continuous_bit_for_bit():
    def set_state(x, g, obs):
        # after one step both states are float32 (Gymnasium's first step is in float64,
        # from a start drawn by another generator; the unit tests check that step)
        obs, *_ = x.step(np.array([0.5], np.float32))
        g.state = obs.copy()
        return obs

    def policy(rng, obs):
        # pump energy (clipped beyond [-1, 1] half the time), else noise: reaches the goal,
        # the left wall and the speed limit
        push = np.sign(obs[1]) * rng.choice([0.7, 1.3]) if rng.random() < 0.8 else rng.uniform(-1.5, 1.5)
        return np.array([push], np.float32)

    steps = 0
    reached = 0
    for (ox, rx, tx, trx, _), (og, rg, tg, _, _) in rollout_pair(
            "classic/MountainCarContinuous-v0", "MountainCarContinuous-v0", set_state, policy, 20):
        np.testing.assert_array_equal(ox, og, err_msg=f"observation at step {steps}")
        assert rx == np.float32(rg), f"reward at step {steps}"
        assert tx == tg, f"terminated at step {steps}"
        reached += tx
        steps += 1
    assert reached >= 10 and steps > 1000
