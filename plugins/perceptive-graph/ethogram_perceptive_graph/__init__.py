"""Davesne & Barret's perceptive-graph learner (1999) for ethogram's task hierarchies.

Each task (agent) of a :class:`~ethogram.hierarchy.Hierarchy` can be given a
``perceptive_graph`` learner: it learns, from binary failure signals only, which of its
choices keeps its constraint in each perceptive state, by a graph of perceptive states and
choices whose binary qualities follow a minimax consistency law (P1 §2).

Public API:

* :class:`PerceptiveGraphLearner` - the learner (registry name ``perceptive_graph``);
* :class:`PerceptiveGraph` - one agent's graph, its incremental back-propagation, DOT export;
* :class:`Area` - a perceptual area cut into boxes;
* :class:`P1Signals`, :class:`WallKept`, :class:`ConflictDetector` - the FWL / FWR / BLK
  feedback signals of P1's Khepera experiment;
* :func:`agents`, :func:`export_dot`, :func:`summaries` - every agent of a controller at once.
"""

from __future__ import annotations

from ethogram_perceptive_graph.areas import DEFAULT_BINS, DEFAULT_RANGES, IR_MAX, Area
from ethogram_perceptive_graph.graph import P_ERR, PerceptiveGraph
from ethogram_perceptive_graph.learner import (
    LOWER_AGENT_INPUTS,
    MASTER_AGENT_INPUTS,
    PerceptiveGraphLearner,
)
from ethogram_perceptive_graph.signals import (
    WALL_LOST_DISTANCE,
    WALL_LOST_STEPS,
    ConflictDetector,
    P1Signals,
    WallKept,
    context_of,
)
from ethogram_perceptive_graph.tools import agents, export_dot, summaries

__all__ = [
    "Area",
    "ConflictDetector",
    "DEFAULT_BINS",
    "DEFAULT_RANGES",
    "IR_MAX",
    "LOWER_AGENT_INPUTS",
    "MASTER_AGENT_INPUTS",
    "P1Signals",
    "P_ERR",
    "PerceptiveGraph",
    "PerceptiveGraphLearner",
    "WALL_LOST_DISTANCE",
    "WALL_LOST_STEPS",
    "WallKept",
    "agents",
    "context_of",
    "export_dot",
    "summaries",
]
