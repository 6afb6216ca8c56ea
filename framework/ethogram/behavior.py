"""The Behavior contract: a module that may want control and, when it has it, commands the body.

A behavior is *active* when its activation condition holds (``applicable``) and, for an
alternative behavior, while a learner's activation is running; it *has an output* when
``command`` returns a :class:`~ethogram.types.Command` rather than ``None``; it is *in use*
when the arbiter gives it control (Michaud & Mataric 1998, §2: "a behavior can be activated
but may not have direct control of the robot").

Concrete behaviors are usually ``@attrs.define`` classes whose fields are their parameters, so
that specs can validate parameter names and types before instantiation.

**What the kernel hands a behavior.** A parameter named ``period`` (:data:`PERIOD`) is the
robot's control period in seconds: whoever builds the behavior for a robot — a robot spec,
a scene offering behaviors as actions — passes the robot's ``control_period`` there, so a
behavior that counts time in cycles never repeats it in a spec (a spec that sets it is an
error). **Lifecycle** (in the spirit of py_trees' ``initialise`` / ``terminate``): the
controller calls :meth:`Behavior.gain_control` in the cycle a behavior takes control,
:meth:`Behavior.lose_control` in the cycle it loses it (or when the trial ends while it has
it), and, for alternative behaviors, :meth:`Behavior.activated` / :meth:`Behavior.deactivated`
when a learner's activation starts and ends. A behavior that does not override them costs
nothing: the controller skips the calls.
"""

from __future__ import annotations

import abc
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ethogram.copyable import KeepsState
from ethogram.types import BehaviorKind, Command

if TYPE_CHECKING:
    from ethogram.batch import BehaviorBatch

__all__ = ["Behavior", "always_applicable", "overrides", "task_of", "PERIOD", "with_period"]

#: the behavior parameter that receives the robot's control period, seconds
PERIOD = "period"


class Behavior(KeepsState, abc.ABC):
    """Base class of every behavior.

    Class attributes a subclass sets:
        name: the registry name (``snake_case``), unique among installed behaviors.
        symbol: the one-letter symbol recorded in the trace when the behavior is in use.
        kind: a :class:`~ethogram.types.BehaviorKind`.
        task: for a task-behavior, the task it activates (see :func:`task_of`).
        duration: for alternative behaviors, seconds the behavior stays activated once a
            learner activates it (``None``: until the learner decides again). May be
            overridden per instance (make it a field).
    """

    name: ClassVar[str]
    symbol: ClassVar[str]
    kind: ClassVar[BehaviorKind]
    #: for a task-behavior, the letter of the task it activates (Michaud & Mataric 1998, §3:
    #: "separate learning trees are used for each task, determined by the activated
    #: task-behavior"). ``None`` (default): derived — its own :attr:`symbol` if it has an
    #: activation condition of its own, else none; ``""``: it activates no task and serves
    #: whichever task is active (as Velocity-control does).
    task: ClassVar[str | None] = None
    #: observation keys :meth:`applicable` and :meth:`command` read: ``ethogram validate``
    #: checks that the scene provides them (empty: not checked)
    observes: ClassVar[tuple[str, ...]] = ()
    duration: float | None = None

    def reset(self, rng: np.random.Generator) -> None:  # noqa: B027 - optional hook
        """Forget any internal state at the start of a trial; draw randomness only from ``rng``."""

    def applicable(self, observation: Mapping[str, Any]) -> bool:
        """The pre-programmed activation condition. Alternative behaviors keep the default."""
        return True

    @abc.abstractmethod
    def command(self, observation: Mapping[str, Any]) -> Command | None:
        """The actuator command this behavior proposes now, or ``None`` for no output.

        Called only while the behavior is active. Must not allocate more than the command.
        """

    def gain_control(self, observation: Mapping[str, Any]) -> None:  # noqa: B027
        """The arbiter gave this behavior control this cycle; it did not have it the last.

        Called before :meth:`command` of that cycle: the place to restart a manoeuvre.
        """

    def lose_control(self) -> None:  # noqa: B027 - optional hook
        """This behavior had control in the last cycle and has lost it (another behavior won,
        nobody did, or the trial ended)."""

    def activated(self) -> None:  # noqa: B027 - optional hook
        """A learner activated this (alternative) behavior; its activation runs for
        :attr:`duration` seconds from this cycle. Called again when it is activated anew."""

    def deactivated(self) -> None:  # noqa: B027 - optional hook
        """The activation ended: its time ran out, the learner replaced it, or the trial
        ended."""

    def trace_symbol(self, observation: Mapping[str, Any]) -> str:
        """The symbol recorded when this behavior is in use.

        Task-behaviors of Michaud & Mataric (1998, §2.1) record their *task* (``S`` or ``H``),
        which may depend on the situation (Velocity-control serves both tasks).
        """
        return self.symbol

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        """Observations the conformance checks feed the behavior (override for real inputs)."""
        return [{}]

    @classmethod
    def batched(cls, behaviors: Sequence[Behavior]) -> BehaviorBatch | None:
        """A batched implementation over ``behaviors`` (instances of this class, one per
        robot of a swarm), or ``None`` (the default): then each instance is asked on its own
        robot's observation, as its controller would ask it.

        A behavior offers one for speed at swarm scale only: the batch must give every robot
        the command (and draw the random numbers) the instance would (see
        :mod:`ethogram.batch`). It may return ``None`` for instances it cannot batch (say,
        parameters that differ between robots).
        """
        return None


def overrides(behavior: Behavior, method: str) -> bool:
    """Whether ``behavior`` replaces :class:`Behavior`'s ``method`` (so a caller may skip
    calling the default, which does nothing)."""
    bound = getattr(behavior, method, None)
    return getattr(bound, "__func__", None) is not getattr(Behavior, method)


def with_period(component: Any, params: Mapping[str, Any], control_period: float
                ) -> dict[str, Any]:
    """``params`` with :data:`PERIOD` set to ``control_period`` if ``component`` takes it.

    Raises:
        ValueError: ``params`` sets :data:`PERIOD` itself (``"period: ..."``).
    """
    from ethogram.params import parameters

    out = dict(params)
    if PERIOD in out:
        raise ValueError(f"{PERIOD}: is the robot's control period, handed to the behavior by "
                         f"the kernel; remove it and set [robot] control_period instead")
    if PERIOD in parameters(component):
        out[PERIOD] = float(control_period)
    return out


def task_of(behavior: Behavior) -> str | None:
    """The task a task-behavior activates (``None`` for none, and for other kinds).

    Its declared :attr:`Behavior.task`, else its symbol when it has an activation condition of
    its own (a behavior that is always active cannot tell which task is on).
    """
    if behavior.kind is not BehaviorKind.TASK:
        return None
    declared = getattr(behavior, "task", None)
    if declared is not None:
        return declared or None
    return None if always_applicable(behavior) else behavior.symbol


def always_applicable(behavior: Behavior) -> bool:
    """Whether ``behavior``'s activation condition is :meth:`Behavior.applicable`'s default
    (always true), so that a controller or arbiter need not ask it every cycle.

    Decided from the method the instance resolves now (its class's, or one set on the
    instance); a caller that precomputes it at build time assumes behaviors do not swap their
    ``applicable`` afterwards.
    """
    method = getattr(behavior, "applicable", None)
    return getattr(method, "__func__", None) is Behavior.applicable
