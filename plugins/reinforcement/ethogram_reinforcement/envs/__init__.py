"""The small domains of P3 as Gymnasium envs.

Importing :mod:`ethogram_reinforcement` registers them with Gymnasium::

    import gymnasium, ethogram_reinforcement
    env = gymnasium.make("ethogram/BlockStacking-v0")
"""

from __future__ import annotations

from ethogram_reinforcement.envs.blocks import BlockStackingEnv
from ethogram_reinforcement.envs.gridworld import GridWorldEnv
from ethogram_reinforcement.envs.multigoal import MultiGoalGridEnv

__all__ = ["BlockStackingEnv", "GridWorldEnv", "MultiGoalGridEnv", "GYMNASIUM_IDS", "register"]

#: gymnasium id -> entry point
GYMNASIUM_IDS = {
    "ethogram/BlockStacking-v0": "ethogram_reinforcement.envs.blocks:BlockStackingEnv",
    "ethogram/MultiGoalGrid-v0": "ethogram_reinforcement.envs.multigoal:MultiGoalGridEnv",
    "ethogram/GridWorld-v0": "ethogram_reinforcement.envs.gridworld:GridWorldEnv",
}


def register() -> None:
    """Register the envs with Gymnasium (idempotent)."""
    import gymnasium

    for env_id, entry_point in GYMNASIUM_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point)
