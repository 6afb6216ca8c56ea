"""Michaud & Mataric's learner: learning from the history of behavior use (Machine Learning
31, 1998, §2), as an ethogram plugin.

Register it in a robot spec as a decision point::

    [learners.history]
    type = "behavior_history"
    options = ["observe", "follow_side", "rest", "turn_randomly"]
    when = "cycle"          # P2 evaluates at every cycle spent at a maintenance node

The learning Pioneer forager is the registered robot spec ``pioneer-history``; the
reproduction of P2 §4 is ``python -m ethogram_behavior_history.reproduce``.
"""

from __future__ import annotations

from ethogram_behavior_history._evaluation import DURATION_MEMORY, TaskClock, TaskDurations
from ethogram_behavior_history._got import GlobalOptionsTable
from ethogram_behavior_history._learner import (
    DELETION_THRESHOLD,
    PAPER_SYMBOLS,
    TASK_NAMES,
    BehaviorHistory,
    Choice,
)
from ethogram_behavior_history._tree import (
    END,
    PERFORMANCE_MEMORY,
    Expectations,
    HistoryTree,
    ListNotationError,
    Node,
)

__all__ = [
    "BehaviorHistory",
    "Choice",
    "DELETION_THRESHOLD",
    "DURATION_MEMORY",
    "END",
    "Expectations",
    "GlobalOptionsTable",
    "HistoryTree",
    "ListNotationError",
    "Node",
    "PAPER_SYMBOLS",
    "PERFORMANCE_MEMORY",
    "TASK_NAMES",
    "TaskClock",
    "TaskDurations",
]
