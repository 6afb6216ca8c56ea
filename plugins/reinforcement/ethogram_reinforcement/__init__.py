"""ethogram-reinforcement: the Rochester learners of P3 and their small domains.

Learners (kernel :class:`ethogram.Learner` s, registered by name): ``q_learning``,
``monolithic_q``, ``lion``, ``modular_q``, ``hybrid_q``, ``lec_q``, ``lbw_q``,
``statistical_planner``; arbiter ``q_merging``; scenes ``block_stacking``, ``multigoal_grid``,
``grid_world`` (also Gymnasium ids ``ethogram/BlockStacking-v0``, ``ethogram/MultiGoalGrid-v0``,
``ethogram/GridWorld-v0``, registered when this package is imported).
"""

from __future__ import annotations

from ethogram_reinforcement.discretise import Discretiser
from ethogram_reinforcement.envs import (
    GYMNASIUM_IDS,
    BlockStackingEnv,
    GridWorldEnv,
    MultiGoalGridEnv,
    register,
)
from ethogram_reinforcement.lion import LionLearner
from ethogram_reinforcement.modular import (
    GreatestMass,
    HybridQ,
    LookaheadNearestNeighbour,
    MergingArbiter,
    ModularQ,
    NearestNeighbour,
    QMergingArbiter,
)
from ethogram_reinforcement.qlearning import MonolithicQ, QLearner
from ethogram_reinforcement.social import ExternalCriticQ, WatchingQ
from ethogram_reinforcement.statistics import StatisticalPlanner, non_dominated, wilson_interval

__all__ = [
    "BlockStackingEnv",
    "Discretiser",
    "ExternalCriticQ",
    "GYMNASIUM_IDS",
    "GreatestMass",
    "GridWorldEnv",
    "HybridQ",
    "LionLearner",
    "LookaheadNearestNeighbour",
    "MergingArbiter",
    "ModularQ",
    "MonolithicQ",
    "MultiGoalGridEnv",
    "NearestNeighbour",
    "QLearner",
    "QMergingArbiter",
    "StatisticalPlanner",
    "WatchingQ",
    "non_dominated",
    "register",
    "wilson_interval",
]

register()
