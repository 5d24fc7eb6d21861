"""minatar/ against the minatar package, step for step, fed the same random draws.

Breakout draws once an episode (the ball's start side, randint(2) in MinAtar); with sticky
actions off, that is its only draw. MinAtar's draws are made to be Xplore's: the start
Xplore drew is read off its first observation and handed to MinAtar's game through a
stand-in for its RandomState, which refuses any other draw. The other four games draw
every frame, and are not compared here (issue 19 notes what that needs)."""
import numpy as np
import pytest

import xplore

import minatar  # packaging/python_env.sh installs it (without its dependencies)


class Draws:
    """A RandomState whose only answer is the planned randint(2)."""

    def __init__(self, start):
        self.start = start

    def randint(self, n):
        assert n == 2, f"MinAtar asked for randint({n}), which the plan does not hold"
        return self.start

    def __getattr__(self, name):
        raise AssertionError(f"MinAtar drew with {name}, which the plan does not hold")


@pytest.mark.parametrize("version", ["v0", "v1"])
def test_breakout_step_for_step(version):
    x = xplore.make(f"minatar/Breakout-{version}", sticky_action_prob=0.0)
    full = [0, 1, 2, 3, 4, 5] if version == "v0" else minatar.Environment("breakout").minimal_action_set()
    assert x.action_space.n == len(full)
    rng = np.random.default_rng(0)
    steps = starts = rewards = 0

    def policy(obs):
        # mostly follow the ball with the paddle (long episodes that break bricks), else random
        if rng.random() < 0.2:
            return int(rng.integers(len(full)))
        ball, paddle = np.argwhere(obs[:, :, 1])[0][1], np.argwhere(obs[9, :, 0])[0][0]
        want = 0 if ball == paddle else (1 if ball < paddle else 3)
        return full.index(want)

    for episode in range(100):
        obs, _ = x.reset(seed=episode)
        start = 1 if obs[3, 9, 1] else 0  # the ball on row 3, at the right wall or the left
        assert obs[3, 9 * start, 1] == 1
        m = minatar.Environment("breakout", sticky_action_prob=0.0)
        m.env.random = Draws(start)
        m.reset()
        starts += start
        np.testing.assert_array_equal(obs, m.state().astype(np.float32), err_msg=f"episode {episode} start")
        for t in range(10000):
            a = policy(obs)
            obs, reward, terminated, truncated, _ = x.step(a)
            m_reward, m_terminal = m.act(full[a])
            assert reward == m_reward and terminated == m_terminal, f"episode {episode} step {t}"
            rewards += reward
            np.testing.assert_array_equal(obs, m.state().astype(np.float32), err_msg=f"episode {episode} step {t}")
            steps += 1
            if terminated or truncated:
                break
    assert 0 < starts < 100 and steps > 1000 and rewards > 30  # both starts, whole episodes, bricks broken
