# SPDX-License-Identifier: MIT
"""gymnasium/Env-v0: any Gymnasium env as an Xplore env, by id or entry point, in this
process (xplore.make) and in the command line's embedded interpreter (xplore check, run)."""
import os
import subprocess
import sys
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import xplore
from xplore import plugins

HERE = Path(__file__).resolve().parent


def cli(*args, **env):
    """The xplore command line with this folder importable (custom_envs)."""
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]),
                       XPLORE_PYTHON=sys.executable, **env)
    return subprocess.run([plugins.command_line(), *args], capture_output=True, text=True, env=environment)


def test_a_gymnasium_id_steps_as_gymnasium_steps_it():
    hosted = xplore.make("gymnasium/Env-v0", gymnasium_id="CartPole-v1")
    direct = gymnasium.make("CartPole-v1")
    assert hosted.max_episode_steps == 500 and hosted.action_space == gymnasium.spaces.Discrete(2)
    check_env(hosted, skip_render_check=True)
    a, _ = hosted.reset(seed=11)
    b, _ = direct.reset(seed=11)
    rng = np.random.default_rng(0)
    for t in range(500):
        np.testing.assert_array_equal(a, b)
        action = int(rng.integers(2))
        a, ra, ta, tra, _ = hosted.step(action)
        b, rb, tb, trb, _ = direct.step(action)
        assert (ra, ta, tra) == (rb, tb, trb)
        if ta or tra:
            break


def test_an_entry_point_with_kwargs_and_a_flattened_dict():
    sys.path.insert(0, str(HERE))
    env = xplore.make("gymnasium/Env-v0", entry_point="custom_envs:DictWalk", kwargs={"start": 4.0}, flatten=True,
                      max_episode_steps=50)
    assert env.observation_space.shape == (2,) and env.max_episode_steps == 50
    obs, _ = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(np.array([1.0], np.float32))
    assert terminated and info["is_success"]  # 4 + 1 is within 0.5 of the goal


def test_a_python_exception_names_the_env_the_step_and_the_python_error():
    sys.path.insert(0, str(HERE))
    env = xplore.make("gymnasium/Env-v0", entry_point="custom_envs:Walk", kwargs={"fail_at": 3}, max_episode_steps=10)
    env.reset(seed=0)
    env.step(np.zeros(1, np.float32))
    env.step(np.zeros(1, np.float32))
    with pytest.raises(RuntimeError, match=r"(?s)env 'gymnasium/Env-v0': step 3: .*custom_envs:Walk.*"
                                           r"ValueError: the walk was told to fail at step 3"):
        env.step(np.zeros(1, np.float32))


def test_parameters_are_checked():
    with pytest.raises(ValueError, match="set exactly one of gymnasium_id"):
        xplore.make("gymnasium/Env-v0")
    with pytest.raises(ValueError, match=r"entry_point.*module:Class"):
        xplore.make("gymnasium/Env-v0", entry_point="custom_envs.Walk")
    with pytest.raises(RuntimeError, match="has no registered time limit; set max_episode_steps"):
        sys.path.insert(0, str(HERE))
        xplore.make("gymnasium/Env-v0", entry_point="custom_envs:Walk")


def test_xplore_check_runs_the_conformance_suites_in_an_embedded_interpreter():
    out = cli("check", "gymnasium/Env-v0", "--set", "entry_point=custom_envs:Walk", "--set", "max_episode_steps=20")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "0 failed" in out.stdout and "PASS  gymnasium/Env-v0" in out.stdout


def test_a_run_that_fails_in_python_stops_naming_the_env_and_the_step(tmp_path):
    manifest = HERE.parents[0] / "cli" / "data" / "tiny.toml"
    out = cli("run", str(manifest), "--set", f"run.output={tmp_path}",
              "--set", 'env={ id = "gymnasium/Env-v0", entry_point = "custom_envs:Walk", max_episode_steps = 50, '
                       'kwargs = { fail_at = 30 } }')
    assert out.returncode != 0
    text = out.stdout + out.stderr
    assert "env 'gymnasium/Env-v0': step failed at step 30" in text, text
    assert "ValueError: the walk was told to fail at step 30" in text, text


def test_info_keys_become_episode_measures_in_python_and_in_a_run(tmp_path):
    sys.path.insert(0, str(HERE))
    env = xplore.make("gymnasium/Env-v0", entry_point="custom_envs:Walk", max_episode_steps=3, measures="x")
    assert env.episode_measures == ("x",)
    env.reset(seed=0)
    assert np.isnan(env.measure_episode()["x"])  # reset's info has no x
    for t in range(3):
        obs, *_, terminated, truncated, info = env.step(np.ones(1, np.float32))
        assert env.measure_episode()["x"] == pytest.approx(float(obs[0]))
    assert truncated and info["episode_measures"]["x"] == pytest.approx(float(obs[0]))
    with pytest.raises(ValueError, match=r"measures.*'X'.*lower-case"):
        xplore.make("gymnasium/Env-v0", entry_point="custom_envs:Walk", max_episode_steps=3, measures="X")
    missing = xplore.make("gymnasium/Env-v0", entry_point="custom_envs:Walk", max_episode_steps=3, measures="x, y")
    missing.reset(seed=0)
    with pytest.raises(RuntimeError, match=r"step 1: info has no 'y', which `measures` names"):
        missing.step(np.ones(1, np.float32))
    # through the kernel: env/x (training) and eval_x (evaluation) columns, on the track
    manifest = HERE.parents[0] / "cli" / "data" / "tiny.toml"
    out = cli("run", str(manifest), "--set", f"run.output={tmp_path}",
              "--set", 'env={ id = "gymnasium/Env-v0", entry_point = "custom_envs:Walk", max_episode_steps = 20, '
                       'measures = "x" }')
    assert out.returncode == 0, out.stdout + out.stderr
    import pandas
    metrics = pandas.read_csv(next(tmp_path.rglob("metrics.csv")))
    for column in ("env/x", "eval_x"):
        assert metrics[column].between(-10, 10).all(), metrics[column]
