"""The Behavior contract: a module that may want control and, when it has it, commands the body.

A behavior is *active* when its activation condition holds (``applicable``) and, for an
alternative behavior, while a learner's activation is running; it *has an output* when
``command`` returns a :class:`~ethogram.types.Command` rather than ``None``; it is *in use*
when the arbiter gives it control (Michaud & Mataric 1998, §2: "a behavior can be activated
but may not have direct control of the robot").

Concrete behaviors are usually ``@attrs.define`` classes whose fields are their parameters, so
that specs can validate parameter names and types before instantiation.
"""

from __future__ import annotations

import abc
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from ethogram.copyable import KeepsState
from ethogram.types import BehaviorKind, Command

__all__ = ["Behavior", "always_applicable"]


class Behavior(KeepsState, abc.ABC):
    """Base class of every behavior.

    Class attributes a subclass sets:
        name: the registry name (``snake_case``), unique among installed behaviors.
        symbol: the one-letter symbol recorded in the trace when the behavior is in use.
        kind: a :class:`~ethogram.types.BehaviorKind`.
        duration: for alternative behaviors, seconds the behavior stays activated once a
            learner activates it (``None``: until the learner decides again). May be
            overridden per instance (make it a field).
    """

    name: ClassVar[str]
    symbol: ClassVar[str]
    kind: ClassVar[BehaviorKind]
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


def always_applicable(behavior: Behavior) -> bool:
    """Whether ``behavior``'s activation condition is :meth:`Behavior.applicable`'s default
    (always true), so that a controller or arbiter need not ask it every cycle.

    Decided from the method the instance resolves now (its class's, or one set on the
    instance); a caller that precomputes it at build time assumes behaviors do not swap their
    ``applicable`` afterwards.
    """
    method = getattr(behavior, "applicable", None)
    return getattr(method, "__func__", None) is Behavior.applicable
