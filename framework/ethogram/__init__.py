"""ethogram — a kernel for behavior-based robots.

Importing ``ethogram`` loads no plugin; :func:`get_plugin_manager` does, explicitly.
"""

from __future__ import annotations

from ethogram.arbiter import Arbiter
from ethogram.behavior import Behavior
from ethogram.body import Body
from ethogram.controller import Controller, DecisionPoint
from ethogram.errors import EthogramError, SpecError, UserError
from ethogram.hierarchy import Hierarchy
from ethogram.hookspecs import hookimpl
from ethogram.learner import Learner
from ethogram.plugins import PluginManager, get_plugin_manager
from ethogram.registry import Registry
from ethogram.sensor import Sensor
from ethogram.subsumption import Subsumption
from ethogram.types import (
    OBSERVE,
    BehaviorKind,
    Command,
    Decision,
    LearnerChoice,
    Pose,
    Suppression,
    TraceEntry,
)

__all__ = [
    "OBSERVE",
    "Arbiter",
    "Behavior",
    "BehaviorKind",
    "Body",
    "Command",
    "Controller",
    "Decision",
    "DecisionPoint",
    "EthogramError",
    "Hierarchy",
    "Learner",
    "LearnerChoice",
    "PluginManager",
    "Pose",
    "Registry",
    "Sensor",
    "SpecError",
    "Subsumption",
    "Suppression",
    "TraceEntry",
    "UserError",
    "get_plugin_manager",
    "hookimpl",
]
