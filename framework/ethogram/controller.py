"""A robot's controller: behaviors + arbiter + learners at decision points.

``act(observation) -> Command`` runs one control cycle:

1. decision points due *before* arbitration (``when = "cycle"`` always, ``when = "idle"`` when
   none of the learner's options is running) ask their learner, and the option chosen is
   activated for its preset time (:attr:`Behavior.duration`);
2. each behavior is *active* if its activation condition holds (an alternative behavior also
   needs a running activation) and, if the arbiter looks at proposals, proposes a command;
3. the arbiter decides who controls (and reports the choices its own learners made, e.g. a
   hierarchy's tasks); the winner's command is returned (stop if nobody);
4. the trace entry is updated in place: behavior in use, its symbol, kind, the decision, the
   active behaviors, and the learner choices of this cycle;
5. decision points due *after* arbitration (``when = "maintenance"``: control has just passed
   to a maintenance behavior, Michaud & Mataric 1998, §2.3) ask their learner; while that
   behavior keeps control the learner may ``reconsider`` and replace its choice (P2's
   override); every learner then observes the trace entry.

The behaviors' lifecycle (:class:`~ethogram.Behavior`): in step 3 a behavior that takes
control is told (``gain_control``) before its command is asked for, and the one that lost it
(``lose_control``); an activation that starts or ends tells its behavior (``activated``,
``deactivated``); the end of a trial ends control and activations. Only behaviors that
override these methods are called, and only when something changes.

Before the first cycle every learner is given the robot's behaviors (``bind_behaviors``), so
that it can check the names its parameters give and derive what it can from the behaviors'
kinds; its complaint (``ValueError("<parameter>: ...")``) is reported at
``<decision point>.<parameter>``.

Nothing in a cycle allocates except the trace's tuple of active behaviors and the rare
learner choice. A behavior that keeps the default activation condition (always true) is not
asked for it: the controller knows the answer from the moment it is built. A controller never
imports a scene: it can drive a real robot as well. A swarm's controllers are stepped together,
as arrays, by :class:`ethogram.batch.ControllerBatch`, each as this class would step it.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from ethogram.arbiter import Arbiter
from ethogram.behavior import Behavior, always_applicable, overrides
from ethogram.learner import Learner
from ethogram.types import OBSERVE, BehaviorKind, Command, LearnerChoice, TraceEntry

__all__ = ["Controller", "DecisionPoint", "WHEN"]

_KEYED = re.compile(r"^[A-Za-z_][\w.\-]*: ")

#: When a decision point asks its learner.
WHEN = ("maintenance", "idle", "cycle")

_STOP = Command(0.0, 0.0)
_FOREVER = 1 << 62


@attrs.define(eq=False)
class DecisionPoint:
    """A learner asked to choose among behaviors at given moments."""

    name: str
    learner: Learner
    #: behavior names (alternative behaviors to activate) and/or :data:`OBSERVE`
    options: tuple[str, ...]
    when: str = "maintenance"

    def __attrs_post_init__(self) -> None:
        if self.when not in WHEN:
            raise ValueError(f"when: {self.when!r} is not one of {', '.join(WHEN)}")


class Controller:
    """Behaviors, an arbiter and decision points for one robot.

    Args:
        behaviors: behavior instances by name (the order is the order the arbiter sees).
        arbiter: the arbiter; it is bound to ``behaviors`` here.
        decision_points: learners and when they choose.
        control_period: seconds per control cycle (timed activations are counted with it).
        name: the robot's name, for traces and errors.
    """

    def __init__(
        self,
        behaviors: Mapping[str, Behavior],
        arbiter: Arbiter,
        decision_points: Sequence[DecisionPoint] = (),
        *,
        control_period: float = 0.1,
        name: str = "robot",
    ) -> None:
        if control_period <= 0:
            raise ValueError(f"control_period must be positive, got {control_period}")
        self.name = name
        self.behaviors = dict(behaviors)
        self.arbiter = arbiter
        self.decision_points = tuple(decision_points)
        self.control_period = float(control_period)
        self._names = tuple(self.behaviors)
        self._list = [self.behaviors[n] for n in self._names]
        self._index = {n: i for i, n in enumerate(self._names)}
        self._alternative = [b.kind is BehaviorKind.ALTERNATIVE for b in self._list]
        self._maintenance = {n for n, b in self.behaviors.items()
                             if b.kind is BehaviorKind.MAINTENANCE}
        arbiter.bind(self.behaviors)
        for dp in self.decision_points:
            for option in dp.options:
                if option != OBSERVE and option not in self._index:
                    raise ValueError(f"{dp.name}.options: {option!r} is not a behavior of "
                                     f"{name} (behaviors: {', '.join(self._names)})")
                if option != OBSERVE and not self._alternative[self._index[option]]:
                    raise ValueError(f"{dp.name}.options: {option!r} is a "
                                     f"{self.behaviors[option].kind} behavior; a learner "
                                     f"activates alternative behaviors only (or {OBSERVE!r})")
            try:
                dp.learner.bind_behaviors(self.behaviors)
                dp.learner.bind(dp.options)
            except ValueError as exc:
                text = str(exc)
                if _KEYED.match(text) and not text.startswith(f"{dp.name}."):
                    text = f"{dp.name}.{text}"
                raise ValueError(text) from None
        self._timers = [0] * len(self._list)
        #: lifecycle methods the behaviors override (the others are never called)
        self._gains = {n: b.gain_control for n, b in self.behaviors.items()
                       if overrides(b, "gain_control")}
        self._loses = {n: b.lose_control for n, b in self.behaviors.items()
                       if overrides(b, "lose_control")}
        self._activated = [b.activated if overrides(b, "activated") else None
                           for b in self._list]
        self._deactivated = [b.deactivated if overrides(b, "deactivated") else None
                             for b in self._list]
        self._lifecycle = bool(self._gains or self._loses)
        #: the symbol of behaviors that do not compute it per situation (saves a call a cycle)
        self._symbols = [b.symbol if type(b).trace_symbol is Behavior.trace_symbol else None
                         for b in self._list]
        self._timed = tuple(i for i, alt in enumerate(self._alternative) if alt)
        self._before = tuple(dp for dp in self.decision_points if dp.when in ("cycle", "idle"))
        self._after = tuple(dp for dp in self.decision_points if dp.when == "maintenance")
        self._observers = tuple(dp.learner for dp in self.decision_points)
        self._active_names: dict[int, tuple[str, ...]] = {}
        self._uses_proposals = arbiter.uses_proposals
        # A behavior with the default activation condition is not asked every cycle: a task,
        # maintenance or basic one is always active (its bit is in _always, unless the arbiter
        # wants proposals, which every active behavior is asked for), an alternative one while
        # its activation runs.
        checked = [not always_applicable(b) for b in self._list]
        self._always = 0 if self._uses_proposals else sum(
            1 << i for i, (alt, check) in enumerate(zip(self._alternative, checked, strict=True))
            if not alt and not check)
        self._table = tuple((i, 1 << i, b, alt, check) for i, (b, alt, check)
                            in enumerate(zip(self._list, self._alternative, checked, strict=True))
                            if not self._always >> i & 1)
        #: per behavior name: index, behavior, symbol (or None: ask trace_symbol), kind
        self._winners = {n: (i, b, self._symbols[i], b.kind) for i, (n, b)
                         in enumerate(zip(self._names, self._list, strict=True))}
        self._proposals: list[Command | None] = [None] * len(self._list)
        self._masked = getattr(arbiter, "select_masked", None)
        self._lists_of = self._lists  # bound once: the fast path hands it on every cycle
        self._previous: str | None = None
        self._rng = np.random.default_rng()
        self.trace = TraceEntry()
        self.cycle = 0

    # --- runs and trials ----------------------------------------------------------------------

    def learners(self) -> dict[str, Learner]:
        """Every learner of this robot: decision points' and the arbiter's, by name."""
        found = {dp.name: dp.learner for dp in self.decision_points}
        found.update(self.arbiter.learners())
        return found

    def reset(self, seed: int | np.random.Generator | None = None) -> None:
        """Start a run: all randomness below comes from ``seed``; learners start afresh."""
        self._rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        for learner, rng in zip(self.learners().values(),
                                self._rng.spawn(len(self.learners())), strict=True):
            learner.reset(rng)
        self.begin_trial(-1)

    def begin_trial(self, trial: int) -> None:
        """Start trial ``trial``: behaviors and arbiter forget, learners are told."""
        self._end_lifecycle()
        rngs = self._rng.spawn(len(self._list) + 1)
        for behavior, rng in zip(self._list, rngs, strict=False):
            behavior.reset(rng)
        self.arbiter.reset(rngs[-1])
        self._timers = [0] * len(self._list)
        self._previous = None
        self.cycle = 0
        self.trace = TraceEntry()
        if trial >= 0:
            for learner in self.learners().values():
                learner.begin_trial(trial)

    def end_trial(self, outcome: Mapping[str, float]) -> None:
        """The trial ended with ``outcome``; every learner is told (and the behavior in
        control, and those activated, that it is over)."""
        self._end_lifecycle()
        for learner in self.learners().values():
            learner.end_trial(outcome)

    def feedback(self, reward: float = 0.0, *, failure: bool = False) -> None:
        """A reward (or failure) from the scene for every learner's last choices.

        Decision-point learners get it directly; the arbiter decides for the learners it owns
        (a merging arbiter passes it on, a hierarchy ignores it: its tasks learn from their
        constraints).
        """
        for dp in self.decision_points:
            dp.learner.feedback(reward, failure=failure)
        self.arbiter.feedback(reward, failure=failure)

    def conclude(self, observation: Mapping[str, Any]) -> None:
        """The episode ended on ``observation`` (no more ``act``): the arbiter may learn from it
        (a hierarchy blames a failure the final observation shows, Davesne & Barret 1999, §2.3).
        """
        self.arbiter.conclude(observation)

    def activate(self, behavior: str, seconds: float | None = None) -> None:
        """Activate alternative ``behavior`` for ``seconds`` (default: its own duration)."""
        i = self._index[behavior]
        if seconds is None:
            seconds = self._list[i].duration
        self._timers[i] = _FOREVER if seconds is None else max(1, round(seconds / self.control_period))
        if self._activated[i] is not None:
            self._activated[i]()

    def _end_lifecycle(self) -> None:
        """Control and every activation end (a trial is over)."""
        if self._previous is not None and self._previous in self._loses:
            self._loses[self._previous]()
        self._previous = None
        for i, left in enumerate(self._timers):
            if left > 0:
                self._timers[i] = 0
                if self._deactivated[i] is not None:
                    self._deactivated[i]()

    def running(self, behavior: str) -> bool:
        """Whether ``behavior``'s activation is running."""
        return self._timers[self._index[behavior]] > 0

    # --- the control cycle --------------------------------------------------------------------

    def act(self, observation: Mapping[str, Any]) -> Command:
        """One control cycle: the command for the actuators."""
        choices: tuple[LearnerChoice, ...] = ()
        for dp in self._before:
            if dp.when == "cycle" or not self._any_running(dp):
                choices += (self._ask(dp, observation),)

        proposals = self._proposals
        timers = self._timers
        uses = self._uses_proposals
        mask = self._always
        pmask = 0
        for i, bit, behavior, alternative, check in self._table:
            if ((not alternative or timers[i] > 0)
                    and (not check or behavior.applicable(observation))):
                mask |= bit
                if uses:
                    proposal = proposals[i] = behavior.command(observation)
                    if proposal is not None:
                        pmask |= bit
        # proposals[i] is meaningful only where bit i of pmask is set
        if self._masked is not None:
            decision = self._masked(observation, mask, pmask, self._lists_of)
        else:
            active, listed = self._lists(mask, pmask)
            decision = self.arbiter.select(observation, active, listed)
        if self.arbiter.choices:  # the arbiter's own learners chose (a task of a hierarchy)
            choices += self.arbiter.choices
        winner = decision.winner
        if self._lifecycle and winner != self._previous:
            if self._previous in self._loses:
                self._loses[self._previous]()
            if winner in self._gains:
                self._gains[winner](observation)
        trace = self.trace
        if winner is None:
            command = None
            trace.symbol = ""
            trace.kind = None
        else:
            i, behavior, symbol, trace.kind = self._winners[winner]
            command = proposals[i] if uses else behavior.command(observation)
            trace.symbol = symbol if symbol is not None else behavior.trace_symbol(observation)
        for i in self._timed:
            if timers[i] > 0:
                timers[i] -= 1
                if not timers[i] and self._deactivated[i] is not None:
                    self._deactivated[i]()

        trace.cycle = self.cycle
        trace.behavior = winner
        trace.decision = decision
        names = self._active_names.get(mask)
        if names is None:
            names = self._active_names[mask] = tuple(
                n for i, n in enumerate(self._names) if mask >> i & 1)
        trace.active = names
        if self._after and winner in self._maintenance:
            if self._previous != winner:
                for dp in self._after:
                    choices += (self._ask(dp, observation),)
            else:
                for dp in self._after:
                    option = dp.learner.reconsider(observation)
                    if option is not None:
                        choices += (self._replace(dp, option),)
        trace.choices = choices
        self._previous = winner
        for learner in self._observers:
            learner.observe(trace)
        self.cycle += 1
        return _STOP if command is None else command

    def _lists(self, mask: int, pmask: int) -> tuple[list[bool], list[Command | None]]:
        """The arbiter's ``active`` and ``proposals`` lists for the bit masks of this cycle."""
        n = len(self._list)
        active = [bool(mask >> i & 1) for i in range(n)]
        proposals = [self._proposals[i] if pmask >> i & 1 else None for i in range(n)]
        return active, proposals

    def _replace(self, dp: DecisionPoint, option: str) -> LearnerChoice:
        """A learner's new choice replaces the running activation of its earlier ones."""
        if option not in dp.options:
            raise ValueError(f"learner {dp.name!r} reconsidered to {option!r}, not one of its "
                             f"options {dp.options}")
        for other in dp.options:
            if other != OBSERVE:
                i = self._index[other]
                if self._timers[i] > 0 and self._deactivated[i] is not None:
                    self._deactivated[i]()
                self._timers[i] = 0
        if option != OBSERVE:
            self.activate(option)
        learner = dp.learner
        return LearnerChoice(dp.name, option, learner.last_criterion, learner.last_values)

    def _any_running(self, dp: DecisionPoint) -> bool:
        return any(self._timers[self._index[o]] > 0 for o in dp.options if o != OBSERVE)

    def _ask(self, dp: DecisionPoint, observation: Mapping[str, Any]) -> LearnerChoice:
        learner = dp.learner
        option = learner.choose(observation)
        if option not in dp.options:
            raise ValueError(f"learner {dp.name!r} chose {option!r}, not one of its options "
                             f"{dp.options}")
        if option != OBSERVE:
            self.activate(option)
        return LearnerChoice(dp.name, option, learner.last_criterion, learner.last_values)

    # --- what the robot needs of a scene ------------------------------------------------------

    def missing_observations(self, keys: set[str] | frozenset[str]) -> list[tuple[str, str]]:
        """``(where, key)`` for every observation key a component reads that ``keys`` lack.

        ``where`` is the component's spec key (``behaviors.<name>``, ``arbiter``,
        ``learners.<name>``); a learner's ``key[i]`` counts as ``key``.
        """
        wanted: list[tuple[str, str]] = []
        for name, behavior in self.behaviors.items():
            wanted += [(f"behaviors.{name}", k) for k in getattr(behavior, "observes", ())]
        wanted += [("arbiter", k) for k in self.arbiter.observes()]
        for dp in self.decision_points:
            wanted += [(f"learners.{dp.name}", k) for k in dp.learner.observes()]
        for name, learner in self.arbiter.learners().items():
            wanted += [(f"arbiter.{name}", k) for k in learner.observes()]
        return [(where, key) for where, key in wanted if key.split("[", 1)[0] not in keys]

    # --- learned state ------------------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        """Every learner's state, by learner name (plain data)."""
        return {name: learner.state_dict() for name, learner in self.learners().items()}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restore what :meth:`state_dict` returned."""
        learners = self.learners()
        unknown = set(state) - set(learners)
        if unknown:
            raise ValueError(f"state for unknown learners {sorted(unknown)} "
                             f"(this robot has {sorted(learners)})")
        for name, value in state.items():
            learners[name].load_state_dict(value)
