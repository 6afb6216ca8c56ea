"""The Arbiter contract: who controls the actuators this cycle, and who was suppressed.

A controller hands its arbiter, every cycle, two lists aligned with the behaviors it was bound
to: which behaviors are *active* and what each active one *proposes* (a command or ``None``).
The arbiter answers with a :class:`~ethogram.types.Decision`. Arbiters should return cached
``Decision`` objects so that a control cycle allocates nothing.
"""

from __future__ import annotations

import abc
from collections.abc import Hashable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ethogram.copyable import KeepsState
from ethogram.types import Command, Decision, LearnerChoice

if TYPE_CHECKING:
    from ethogram.behavior import Behavior
    from ethogram.learner import Learner

__all__ = ["Arbiter"]


class Arbiter(KeepsState, abc.ABC):
    """Base class of every arbiter.

    Class attributes a subclass sets:
        name: the registry name.
    """

    name: ClassVar[str]
    #: the choices the arbiter's own learners (:meth:`learners`) made in the last
    #: :meth:`select`, as :class:`~ethogram.types.LearnerChoice` values named as in
    #: :meth:`learners`: the controller puts them in the cycle's trace entry, so that they are
    #: recorded and drawn on the ethogram like a decision point's. Report a choice when it is
    #: one — a new option or a new criterion — not every cycle a learner keeps the same one;
    #: leave it empty (the default) when none was made
    choices: tuple[LearnerChoice, ...] = ()
    #: whether :meth:`select` looks at ``proposals``; when ``False`` the controller computes
    #: only the winner's command (hierarchies choose before anyone proposes)
    uses_proposals: ClassVar[bool] = True

    def bind(self, behaviors: Mapping[str, Behavior]) -> None:
        """Learn the controller's behaviors, in the order of the lists ``select`` will get.

        Raise :class:`ValueError` naming the offending parameter when the arbiter's parameters
        name behaviors that are not there; specs turn it into an error at the right key.
        """
        self.behaviors = dict(behaviors)
        self.order = tuple(self.behaviors)

    def batch_key(self) -> Hashable | None:
        """What makes two arbiters decide alike, for :class:`ethogram.batch.ControllerBatch`:
        robots whose arbiters return equal keys share their decisions, made once per pattern
        of active behaviors and proposals through ``select_masked(observation, active_mask,
        proposal_mask, lists)``. Return a key only if the decision depends on that pattern
        alone (not on the observation, nor on state the arbiter keeps); ``None`` (the
        default): each robot's arbiter decides for its robot."""
        return None

    def observes(self) -> tuple[str, ...]:
        """Observation keys :meth:`select` reads (its own, not its learners'), so that
        ``ethogram validate`` can check the scene provides them; default: none declared."""
        return ()

    def learners(self) -> Mapping[str, Learner]:
        """Learners owned by the arbiter (e.g. one per task of a hierarchy), by name."""
        return {}

    def feedback(self, reward: float = 0.0, *, failure: bool = False) -> None:
        """A reward (or failure) from the scene; by default passed to :meth:`learners`."""
        for learner in self.learners().values():
            learner.feedback(reward, failure=failure)

    def conclude(self, observation: Mapping[str, Any]) -> None:  # noqa: B027 - optional hook
        """The episode ended on ``observation``: draw any conclusion it allows (no more
        ``select`` follows). A hierarchy assigns the blame for a failure it shows.
        """

    def reset(self, rng: np.random.Generator) -> None:  # noqa: B027 - optional hook
        """Forget per-trial state."""

    @abc.abstractmethod
    def select(
        self,
        observation: Mapping[str, Any],
        active: Sequence[bool],
        proposals: Sequence[Command | None],
    ) -> Decision:
        """Choose the behavior in control.

        Args:
            observation: the robot's current readings.
            active: per bound behavior, whether it is activated and applicable.
            proposals: per bound behavior, its command, or ``None`` (inactive or no output).
        """
