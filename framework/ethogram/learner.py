"""The Learner contract: a decision-point protocol.

A learner is asked to *choose* among named options at decision points, is told what happened
(``observe`` every control cycle, ``feedback`` with rewards or failures), and is told when a
trial ends. Its whole state is plain data (``state_dict``) so that it can be checkpointed to
JSON or npz without pickle and restored exactly.

Where the decision points are is the composer's business, not the learner's: a controller can
ask at every cycle, when a maintenance behavior takes control (Michaud & Mataric 1998, §2.3),
when no alternative behavior is running, or a task of a hierarchy asks for its next child
(Davesne & Barret 1999, §2).
"""

from __future__ import annotations

import abc
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ethogram.copyable import KeepsState
from ethogram.types import TraceEntry

if TYPE_CHECKING:
    from ethogram.behavior import Behavior

__all__ = ["Learner"]


class Learner(KeepsState, abc.ABC):
    """Base class of every learner.

    Class attributes a subclass sets:
        name: the registry name.

    After every :meth:`choose`, ``last_criterion`` names the rule that chose (e.g. ``"TM"``,
    ``"greedy"``) and ``last_values`` holds numbers worth tracing, as ``(label, value)`` pairs.
    """

    name: ClassVar[str]
    last_criterion: str = ""
    last_values: tuple[tuple[str, float], ...] = ()

    def bind_behaviors(self, behaviors: Mapping[str, Behavior]) -> None:  # noqa: B027
        """See the robot's behaviors, by name in arbitration order; called once, before
        :meth:`bind`.

        The place to check every behavior name the learner's parameters give and to derive
        what can be derived from the behaviors' kinds and symbols, so that a misconfiguration
        fails when the robot is built (``ethogram validate``), not as a wrong result. Raise
        ``ValueError("<parameter>: <problem>; <fix>")``: the controller reports it at
        ``<decision point>.<parameter>``.
        """

    def observes(self) -> tuple[str, ...]:
        """Observation keys :meth:`choose` reads (a key, or ``key[i]`` for one element), so
        that ``ethogram validate`` can check the scene provides them; default: none
        declared."""
        return ()

    def bind(self, options: Sequence[str]) -> None:
        """Learn the options this learner chooses among (behavior or task names)."""
        self.options = tuple(options)

    def reset(self, rng: np.random.Generator) -> None:  # noqa: B027 - optional hook
        """Take the generator all of the learner's randomness comes from (once per run)."""

    def begin_trial(self, trial: int) -> None:  # noqa: B027 - optional hook
        """A trial starts; ``trial`` counts from 0 over the whole run."""

    @abc.abstractmethod
    def choose(self, observation: Mapping[str, Any]) -> str:
        """Return one of the bound options for the situation ``observation``."""

    def reconsider(self, observation: Mapping[str, Any]) -> str | None:
        """Asked every further cycle the decision point's moment lasts (``when =
        "maintenance"``: while the maintenance behavior keeps control).

        Return ``None`` to keep the last choice, or an option to replace it: the activation of
        the last choice is cancelled and the new option (if not :data:`OBSERVE`) activated —
        P2's override of a TM recommendation when the condition flips (Michaud & Mataric
        1998, §2.3).
        """
        return None

    def release(self) -> None:  # noqa: B027 - optional hook
        """The decision point lost control (e.g. the task above chose another child).

        The next :meth:`choose` starts afresh: what happens in between was not caused by this
        learner's last choice.
        """

    def observe(self, entry: TraceEntry) -> None:  # noqa: B027 - optional hook
        """See the controller's trace entry of the cycle just decided (reused object: copy it)."""

    def feedback(self, reward: float = 0.0, *, failure: bool = False) -> None:  # noqa: B027
        """A reward for the last choice, or a failure signal blamed on it."""

    def end_trial(self, outcome: Mapping[str, float]) -> None:  # noqa: B027 - optional hook
        """The trial ended with ``outcome`` (e.g. ``{"success": 1.0, "cycles": 812}``)."""

    @abc.abstractmethod
    def state_dict(self) -> dict[str, Any]:
        """The learned state as plain data: dicts, lists, str, int, float, bool, None, arrays."""

    @abc.abstractmethod
    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restore exactly what :meth:`state_dict` returned."""

    def records(self) -> list[dict[str, Any]]:
        """Plain-data records made since the last call, which only figures and reports need.

        The runner calls this after every trial and appends each record to the run's
        ``learners.jsonl`` (append-only, cut back on resume like every log), so a history that
        grows with the number of trials (a per-trial log, a choice trace) need not be part of
        :meth:`state_dict`, which is rewritten after every trial: keep there only what the
        learner needs to continue. Default: no records.
        """
        return []

    def describe(self) -> str:
        """A human-readable account of what was learned."""
        return f"{type(self).__name__}"

    @classmethod
    def settings_for(cls, scene: str, observation: Mapping[str, Any]
                     ) -> Mapping[str, Any] | None:
        """Parameters under which this learner can learn at a decision point of a robot of
        scene ``scene`` that observes ``observation`` (its first observation), or ``None``.

        A learner whose defaults cannot see a scene's state (a tabular learner without a
        discretiser, a modular one without goal activations) returns the configuration it
        ships for that scene or observation layout; ``ethogram compare`` swaps it in with these
        parameters and prints them. ``None`` (the default): its own defaults.
        """
        return None

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        """Observations the conformance checks feed the learner (override for real inputs)."""
        return [{}]
