# SPDX-License-Identifier: MIT
"""xplore.run and xplore.sweep drive the command line's kernel; xplore.load_runs reads
what they wrote back as one DataFrame, every metric and manifest value in it."""
import shutil
from pathlib import Path

import pandas as pd
import pytest

import xplore

DATA = Path(__file__).resolve().parents[1] / "cli" / "data"


def test_run_then_load_runs(tmp_path):
    run_dir = xplore.run(DATA / "tiny.toml", {"run.output": str(tmp_path), "run.seed": 4,
                                               "explorer": {"id": "qxplore-v1"}})
    assert run_dir == tmp_path / "tiny" / "seed4"
    frame = xplore.load_runs(tmp_path)
    metrics = pd.read_csv(run_dir / "metrics.csv")
    assert len(frame) == len(metrics) == 2  # evaluations at 150 and 300
    pd.testing.assert_series_equal(frame["eval_return"], metrics["eval_return"])
    row = frame.iloc[-1]
    assert (row["task"], row["method"], row["seed"], row["run"]) == ("classic/Pendulum-v1", "qxplore-v1", 4, "tiny")
    assert row["learner.hidden"] == 16 and row["trainer.batch_size"] == 16
    assert "qx/eval_return" in frame.columns  # QXplore's own columns come too


def test_load_runs_of_two_methods_fills_what_only_one_reports(tmp_path):
    for explorer in ("epsilon_greedy-v1", "qxplore-v1"):
        xplore.run(DATA / "tiny.toml", {"run.output": str(tmp_path / explorer), "explorer": {"id": explorer},
                                       "trainer.total_steps": 150})
    frame = xplore.load_runs(tmp_path)
    assert sorted(frame["method"]) == ["epsilon_greedy-v1", "qxplore-v1"]
    assert frame.loc[frame["method"] == "epsilon_greedy-v1", "qx/eval_return"].isna().all()


def test_sweep_then_load_runs(tmp_path):
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text(f'[sweep]\nname = "pysweep"\nbase = "{DATA / "tiny.toml"}"\nseeds = [1, 2]\n'
                          '[sweep.variants.short]\n"trainer.total_steps" = 150\n')
    folder = xplore.sweep(sweep_file, jobs=2, output=tmp_path / "out")
    frame = xplore.load_runs(folder)
    assert sorted(frame["seed"]) == [1, 2]


def test_a_failing_run_raises_with_the_kernel_message(tmp_path):
    with pytest.raises(xplore.RunError, match=r"unknown key 'hiden'"):
        xplore.run(DATA / "tiny.toml", {"run.output": str(tmp_path), "learner.hiden": 8})


def test_load_runs_without_runs_says_so(tmp_path):
    with pytest.raises(FileNotFoundError, match="no run"):
        xplore.load_runs(tmp_path)
