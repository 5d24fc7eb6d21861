# SPDX-License-Identifier: MIT
"""Registers every Xplore env with Gymnasium as ``xplore/<plugin>-<Name>-vN``.

Gymnasium's ids allow one namespace, so the Xplore id ``mujoco/SparseHalfCheetah-v1``
becomes ``xplore/mujoco-SparseHalfCheetah-v1`` (``xplore.gymnasium_id`` spells it).
Registered without a TimeLimit: Xplore envs truncate themselves at their own limit."""
import gymnasium

from . import env as _env


def register_all():
    for xplore_id in _env.env_ids():
        gym_id = _env.gymnasium_id(xplore_id)
        if gym_id in gymnasium.registry:
            continue
        gymnasium.register(id=gym_id, entry_point="xplore.env:XploreEnv", kwargs={"xplore_id": xplore_id})
