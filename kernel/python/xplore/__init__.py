# SPDX-License-Identifier: MIT
"""Xplore from Python.

Every Xplore env plugin, first- or third-party, is a ``gymnasium.Env`` (``xplore.make``,
and ``gymnasium.make("xplore/<plugin>-<Name>-vN")`` once this package is imported); the
runs the command line writes come back as one pandas DataFrame (``xplore.load_runs``);
and manifests and sweeps run on the same kernel as ``xplore run`` and ``xplore sweep``
(``xplore.run``, ``xplore.sweep``).
"""
from .env import XploreEnv, env_ids, gymnasium_id, make
from .commands import RunError, run, sweep
from .runs import load_runs
from . import registration as _registration

__all__ = ["XploreEnv", "make", "env_ids", "gymnasium_id", "load_runs", "run", "sweep", "RunError"]

_registration.register_all()
