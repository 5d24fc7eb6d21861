# SPDX-License-Identifier: MIT
"""TensorBoard's own reader (EventAccumulator) reads a run's event files and finds what
metrics.csv holds: every column with a value, at its step, to float32 (within one float32
step, as metrics.csv rounds to 9 digits)."""
from pathlib import Path

import numpy as np
import pandas as pd
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

import xplore

DATA = Path(__file__).resolve().parents[1] / "cli" / "data"


def test_event_files_hold_the_metrics(tmp_path):
    run_dir = xplore.run(DATA / "tiny.toml", {"run.output": str(tmp_path), "explorer": {"id": "qxplore-v1"},
                                               "trainer.total_steps": 450})
    assert list(run_dir.glob("events.out.tfevents.*"))
    events = EventAccumulator(str(run_dir), size_guidance={"scalars": 0})
    events.Reload()
    tags = set(events.Tags()["scalars"])
    metrics = pd.read_csv(run_dir / "metrics.csv")
    assert len(metrics) == 3
    checked = 0
    for column in metrics.columns.drop("step"):
        expected = {int(s): v for s, v in zip(metrics["step"], metrics[column]) if np.isfinite(v)}
        if not expected:
            assert column not in tags, f"{column} has no value in metrics.csv but is in the event file"
            continue
        assert column in tags, f"{column} is in metrics.csv but not in the event file"
        found = {e.step: e.value for e in events.Scalars(column)}
        assert found.keys() == expected.keys(), column
        for step, value in expected.items():
            # the event file holds float32(x), metrics.csv x to 9 significant digits, and
            # float32 of those digits can be x's float32 neighbour (a wall-clock rate once
            # was: 21285.4541 in the CSV, 21285.455078 in the event file): one float32 step
            assert abs(found[step] - np.float32(value)) <= abs(np.spacing(np.float32(value))), f"{column} at step {step}"
        checked += 1
    assert checked >= 20  # the trainer's, the learner's and QXplore's columns
