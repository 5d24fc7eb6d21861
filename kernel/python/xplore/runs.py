# SPDX-License-Identifier: MIT
"""Every run under a folder as one pandas DataFrame.

A run folder is one that holds a ``metrics.csv`` (``<output>/<name>/seed<N>``). Each row of
the frame is a row of a run's metrics, with columns added from the run's
``manifest.resolved.toml``: ``task`` (the env id), ``method`` (the explorer id), ``seed``,
``run`` (the run's name), ``run_dir``, and every parameter of the manifest as
``section.key`` (``learner.hidden``, ``trainer.batch_size``, ...).
"""
import os
import tomllib
from pathlib import Path
from typing import Union

import pandas as pd


def _flatten(table: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten(value, name + "."))
        elif isinstance(value, list):
            out[name] = repr(value)
        else:
            out[name] = value
    return out


def _read_run(run_dir: Path) -> pd.DataFrame:
    metrics = pd.read_csv(run_dir / "metrics.csv")
    manifest_file = run_dir / "manifest.resolved.toml"
    values = {}
    if manifest_file.exists():
        with open(manifest_file, "rb") as f:
            values = _flatten(tomllib.load(f))
    added = {
        "task": values.get("env.id"),
        "method": values.get("explorer.id"),
        "seed": values.get("run.seed"),
        "run": values.get("run.name"),
        "run_dir": str(run_dir),
    }
    added.update(values)
    for column, value in added.items():
        if column not in metrics.columns:
            metrics[column] = value
    return metrics


def load_runs(path: Union[str, os.PathLike]) -> pd.DataFrame:
    """Every run under ``path`` (or the run ``path`` is) as one DataFrame: the metrics
    columns plus task, method, seed, run, run_dir and the manifest's values. Runs whose
    metrics differ in columns (another explorer reports other things) leave those cells
    empty. Raises FileNotFoundError when no run is there."""
    root = Path(path)
    if not root.exists():
        raise FileNotFoundError(f"xplore.load_runs: {root} does not exist")
    files = [root / "metrics.csv"] if (root / "metrics.csv").exists() else sorted(root.rglob("metrics.csv"))
    frames = [_read_run(f.parent) for f in files if f.stat().st_size > 0]
    if not frames:
        raise FileNotFoundError(f"xplore.load_runs: no run (a folder with a metrics.csv) under {root}")
    return pd.concat(frames, ignore_index=True, sort=False)
