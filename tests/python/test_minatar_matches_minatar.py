# SPDX-License-Identifier: MIT
"""minatar/ against the minatar package, step for step, fed the same random draws.

MinAtar draws from a numpy RandomState; Xplore's games draw from xplore::Rng. The
stand-in below answers MinAtar's RandomState calls from xplore::Rng's own stream
(re-implemented here from sdk/src/rng.cc), one Xplore draw for each value MinAtar asks
for, in the order MinAtar asks: rand() is Rng::uniform() (the sticky-action draw of every
step), randint(low, high) is low + Rng::integer(high - low), and rand(n), which Freeway
uses only as sign(rand(n) - 0.5) for its cars' directions, is n draws of Rng::integer(2)
read as 0.25 (negative) or 0.75. Any other call fails the test. So both games see the same
numbers and must give the same states, rewards and ends, sticky actions included.

All five games are compared, -v0 (six actions) and -v1 (MinAtar's minimal sets), over
whole episodes: Asterix's and Seaquest's spawns (rand() < 1/2 for a side, < 1/3 for gold
or a sub, randint for a lane) take the same stand-in; Space Invaders draws nothing but
the sticky action. (A uniform is a multiple of 2^-24, so comparing it with 1/3 in double,
as MinAtar does, or with 1/3 in float, as Xplore does, decides alike.)
"""
import numpy as np
import pytest

import minatar  # packaging/python_env.sh installs it (without its dependencies)
import xplore

MASK = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15


def mix(z):
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


class XploreDraws:
    """A RandomState whose answers are xplore::Rng(seed)'s draws."""

    def __init__(self, seed):
        self.key, self.counter = mix((seed + GOLDEN) & MASK), 0

    def next_u64(self):
        self.counter += 1
        return mix((self.key + GOLDEN * self.counter) & MASK)

    def integer(self, n):
        return (self.next_u64() * n) >> 64

    def rand(self, *size):
        if not size:
            return float(np.float32((self.next_u64() >> 40) * 2.0 ** -24))
        return np.array([0.25 if self.integer(2) == 0 else 0.75 for _ in range(size[0])])

    def randint(self, low, high=None, size=None):
        if high is None:
            low, high = 0, low
        if size is None:
            return low + self.integer(high - low)
        return np.array([low + self.integer(high - low) for _ in range(size)])

    def __getattr__(self, name):
        raise AssertionError(f"MinAtar drew with RandomState.{name}, which this stand-in does not map")


def follow(rng, full, obs, steer):
    """Mostly the game's steering (long episodes), else a random action; random alone for
    games without one."""
    if steer is None or rng.random() < 0.3:
        return int(rng.integers(len(full)))
    return full.index(steer(obs))


def breakout_policy(obs):
    ball, paddle = np.argwhere(obs[:, :, 1])[0][1], np.argwhere(obs[9, :, 0])[0][0]
    return 0 if ball == paddle else (1 if ball < paddle else 3)


def freeway_policy(obs):
    return 2  # up: cross, get hit, cross again


GAMES = [("breakout", "Breakout", breakout_policy, 100), ("freeway", "Freeway", freeway_policy, 6),
         ("asterix", "Asterix", None, 40), ("seaquest", "Seaquest", None, 60),
         ("space_invaders", "SpaceInvaders", None, 30)]


@pytest.mark.parametrize("game,name,policy,episodes", GAMES)
@pytest.mark.parametrize("version", ["v0", "v1"])
def test_step_for_step(game, name, policy, episodes, version):
    x = xplore.make(f"minatar/{name}-{version}")  # sticky actions at MinAtar's 0.1
    full = list(range(6)) if version == "v0" else minatar.Environment(game).minimal_action_set()
    assert x.action_space.n == len(full)
    rng = np.random.default_rng(0)
    steps = rewards = 0
    for episode in range(episodes):
        seed = 1000 + episode
        obs, _ = x.reset(seed=seed)
        m = minatar.Environment(game, sticky_action_prob=0.1)  # a new one: last action noop, as Xplore's
        m.random = m.env.random = XploreDraws(seed)
        m.reset()
        np.testing.assert_array_equal(obs, m.state().astype(np.float32), err_msg=f"episode {episode} start")
        for t in range(10000):
            a = follow(rng, full, obs, policy)
            obs, reward, terminated, truncated, _ = x.step(a)
            m_reward, m_terminal = m.act(full[a])
            where = f"episode {episode} step {t}"
            assert (reward, terminated) == (m_reward, m_terminal), where
            np.testing.assert_array_equal(obs, m.state().astype(np.float32), err_msg=where)
            steps, rewards = steps + 1, rewards + reward
            if terminated or truncated:
                break
    print(f"{name}-{version}: {episodes} episodes, {steps} steps, return {rewards}")
    assert steps > 1000 and rewards > 5  # whole episodes, scoring
