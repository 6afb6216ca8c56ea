"""Value types shared by every component: poses, commands, decisions, trace entries.

``Command`` is a :class:`typing.NamedTuple` rather than an attrs class on purpose: it is created
on the hot path (one per robot per control cycle) and scenes hand it straight to numpy, which
reads tuples without a conversion. Everything else is an ``@attrs.frozen`` value.
"""

from __future__ import annotations

import enum
import math
from typing import NamedTuple

import attrs

__all__ = [
    "BehaviorKind",
    "Command",
    "Pose",
    "Suppression",
    "Decision",
    "LearnerChoice",
    "TraceEntry",
    "OBSERVE",
]

#: The option name that means "activate no alternative behavior" (Michaud & Mataric 1998, §2.3).
OBSERVE = "observe"


class BehaviorKind(enum.StrEnum):
    """What a behavior is for (Michaud & Mataric 1998, §2; Davesne & Barret 1999, §2).

    * ``task`` behaviors achieve the task and are triggered by pre-programmed conditions;
    * ``maintenance`` behaviors keep the robot safe (avoidance) and are triggered likewise;
    * ``alternative`` behaviors add variety and have no a-priori activation condition:
      a learner activates them, for a preset time;
    * ``basic`` behaviors are the leaves of a task hierarchy (P1's B1..B5): always applicable,
      chosen by the task above them.
    """

    TASK = "task"
    MAINTENANCE = "maintenance"
    ALTERNATIVE = "alternative"
    BASIC = "basic"


class Command(NamedTuple):
    """A differential-drive actuator command: wheel speeds in metres per second."""

    left: float
    right: float


STOP = Command(0.0, 0.0)


@attrs.frozen
class Pose:
    """A planar pose: position in metres, heading in radians (counter-clockwise from +x)."""

    x: float = attrs.field(converter=float)
    y: float = attrs.field(converter=float)
    theta: float = attrs.field(default=0.0, converter=float)

    def distance_to(self, other: Pose) -> float:
        """Euclidean distance between the two positions, in metres."""
        return math.hypot(other.x - self.x, other.y - self.y)


@attrs.frozen
class Suppression:
    """Why a behavior that wanted control did not get it."""

    #: the behavior that lost control
    behavior: str
    #: the behavior that took it (or that inhibited it)
    by: str
    #: ``"suppressed"`` (output replaced), ``"inhibited"`` (output blocked) or ``"priority"``
    how: str


@attrs.frozen
class Decision:
    """An arbiter's verdict for one control cycle.

    Arbiters are expected to cache and return the same ``Decision`` object for the same
    situation, so that a control cycle allocates nothing.
    """

    #: name of the behavior whose command goes to the actuators (``None``: nobody, stop)
    winner: str | None
    #: the behaviors that wanted control and why they did not get it
    suppressed: tuple[Suppression, ...] = ()
    #: for hierarchical arbiters, the tasks traversed from the root down to the winner
    path: tuple[str, ...] = ()


@attrs.frozen
class LearnerChoice:
    """A learner's decision at a decision point, as it appears in the trace."""

    #: the learner instance's name in the robot spec
    learner: str
    #: the option chosen (a behavior name, a child task, or :data:`OBSERVE`)
    option: str
    #: the rule that chose it (e.g. ``"TM"``, ``"UO"``, ``"GOT"``, ``"greedy"``, ``"random"``)
    criterion: str = ""
    #: learner-specific numbers worth recording (``eval``, ``E(eval)``, a Q value...)
    values: tuple[tuple[str, float], ...] = ()


@attrs.define(slots=True)
class TraceEntry:
    """What a controller did in one control cycle; learners and recorders read it.

    One entry object is reused across cycles by a controller (it is overwritten in place), so a
    consumer that keeps entries must copy them with :meth:`snapshot`.
    """

    #: control cycle index since the controller's reset
    cycle: int = 0
    #: behavior in control (``None`` when nobody had an output)
    behavior: str | None = None
    #: the trace symbol of that behavior (a task-behavior reports its task letter)
    symbol: str = ""
    #: kind of the behavior in control
    kind: BehaviorKind | None = None
    #: the arbiter's decision
    decision: Decision | None = None
    #: names of the behaviors active (activated and applicable) this cycle
    active: tuple[str, ...] = ()
    #: choices learners made this cycle
    choices: tuple[LearnerChoice, ...] = ()

    def snapshot(self) -> TraceEntry:
        """A copy that later cycles will not overwrite."""
        return attrs.evolve(self)
