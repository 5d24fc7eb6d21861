# SPDX-License-Identifier: MIT
"""The Python page's examples (kernel/python/examples) run as the page says; the
Stable-Baselines3 one where Stable-Baselines3 is installed (it needs PyTorch, which the
test environment leaves out)."""
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "kernel" / "python" / "examples"


def run(script, *args):
    out = subprocess.run([sys.executable, str(EXAMPLES / script), *map(str, args)], capture_output=True, text=True,
                         env=dict(os.environ))
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout


def test_random_rollout():
    assert run("random_rollout.py").startswith("500 steps, return ")


def test_qxplore_on_gymnasium_then_plot(tmp_path):
    printed = run("qxplore_on_gymnasium.py", tmp_path, 1000)
    assert "qx/eval_return" in printed and len(printed.splitlines()) == 3  # header and two evaluations
    metrics = pd.read_csv(next(tmp_path.rglob("metrics.csv")))
    assert list(metrics["env_steps"]) == [1000, 2000]
    assert run("plot_runs.py", tmp_path, tmp_path / "runs.png").startswith("1 runs ->")
    assert (tmp_path / "runs.png").stat().st_size > 10000


@pytest.mark.skipif(importlib.util.find_spec("stable_baselines3") is None, reason="Stable-Baselines3 not installed")
def test_sb3_td3():
    assert "return" in run("sb3_td3.py", 2000)
