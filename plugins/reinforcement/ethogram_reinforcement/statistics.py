"""Planning with statistics (P3 §2; Martin & Allen 1991) as a decision-point learner.

"Probability is compiled experience": the learner counts, for every *event type* it has seen
an option taken in, how often the desired effect followed. A choice request — a confidence
level, candidate actions, the event type of the situation, the desired effect — is answered
with confidence intervals rather than point estimates, and the answer is the set of actions
"for which no other action has a confidence interval whose lower bound is greater than its
upper bound" (§2). With no data the interval is [0, 1] ("in the worst case ... the planner
reasons that the probability lies in the interval [0, 1]").

Event types are nested: the situation's discretised features ``(f1, f2, ..., fk)`` belong to
the event types ``()`` (any situation), ``(f1,)``, ``(f1, f2)``, ..., the full tuple — order
the ``state`` features from the most to the least important. For each action, the interval is
computed on the *most specific* event type holding at least ``min_evidence`` instances of that
action (the narrowest reference class with evidence), then the non-dominated set is formed,
then one action of it is taken by ``tie_break`` — by default P3's rule, "the module then
chooses the most specific of these actions": the action answered from the most specific event
type (equally specific ones uniformly at random, which P3 leaves open).

Interval: the Wilson score interval at ``confidence``. Why Wilson: it is closed-form (no beta
quantiles on the decision path), stays inside [0, 1], keeps close to its nominal coverage at the
small counts a robot has (the normal "Wald" interval collapses to a point at 0 or n successes),
and is less conservative than Clopper–Pearson, so sets tighten sooner.

Execution monitoring (§2): "If it has strong statistical evidence that a sequence of actions
will achieve the desired effects, it can execute that sequence" unmonitored; otherwise it
checks the world after each step. Here: once the chosen option's lower bound reaches
``monitor_threshold``, the learner commits to it for ``commit`` decisions without looking at
the situation (criterion ``"unmonitored"``); below it, every decision re-reads the situation
(``"monitored"``). Outcomes are counted in both modes — the statistics need them anyway.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from statistics import NormalDist
from typing import Any, ClassVar

import attrs
import numpy as np

from ethogram.learner import Learner

from ethogram_reinforcement._random import UniformStream
from ethogram_reinforcement._settings import SceneSettings
from ethogram_reinforcement.discretise import Discretiser, from_plain, to_plain

__all__ = ["wilson_interval", "non_dominated", "StatisticalPlanner", "TIE_BREAKS"]

#: P3 §2: "when no probabilities have been asserted and it has no experience, the planner
#: reasons that the probability lies in the interval [0,1]"
NO_EVIDENCE = (0.0, 1.0)
TIE_BREAKS = ("random", "upper", "likelihood", "specific")


def wilson_interval(successes: int, n: int, confidence: float) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion; [0, 1] without data."""
    if n <= 0:
        return NO_EVIDENCE
    z = NormalDist().inv_cdf(0.5 + confidence / 2.0)
    phat = successes / n
    z2n = z * z / n
    centre = (phat + z2n / 2.0) / (1.0 + z2n)
    half = z * math.sqrt(phat * (1.0 - phat) / n + z2n / (4.0 * n)) / (1.0 + z2n)
    return max(0.0, centre - half), min(1.0, centre + half)


def non_dominated(intervals: Mapping[str, tuple[float, float]]) -> list[str]:
    """The actions no other action dominates (its lower bound above their upper bound)."""
    best_lower = max(lo for lo, _hi in intervals.values())
    return [a for a, (_lo, hi) in intervals.items() if not best_lower > hi]


@attrs.define(eq=False)
class StatisticalPlanner(SceneSettings, Learner):
    """Chooses among options from counted experience and confidence intervals (P3 §2)."""

    name: ClassVar[str] = "statistical_planner"

    #: confidence level of the intervals
    confidence: float = 0.95
    #: situation features, most important first: (observation key, bin edges) pairs
    state: list[Any] = attrs.field(factory=list)
    state_key: str = "state"
    #: instances an event type needs before it is used as the reference class
    min_evidence: int = 1
    #: how one action is taken from the non-dominated set: "specific" (P3 §2: "the module
    #: then chooses the most specific of these actions": the action whose interval comes from
    #: the most specific event type; equally specific ones uniformly at random), "random"
    #: (uniformly: every action the evidence cannot rule out keeps being tried, so the set
    #: tightens — successive elimination), "upper" (highest upper bound, optimistic),
    #: "likelihood" (highest frequency, untried ones at 1/2)
    tie_break: str = "specific"
    #: observation key saying whether the desired effect happened (empty: a positive
    #: reward fed back since the choice means it did; a failure means it did not)
    effect_key: str = ""
    #: lower bound from which a choice runs unmonitored
    monitor_threshold: float = 0.9
    #: decisions a well-supported choice is kept without re-reading the situation
    commit: int = 3

    _disc: Discretiser = attrs.field(init=False, default=None)
    _rng: UniformStream = attrs.field(init=False, factory=UniformStream)
    #: (event type, option) -> [instances, instances with the effect]
    counts: dict[tuple[Hashable, str], list[int]] = attrs.field(init=False, factory=dict)
    _pending: tuple[Hashable, str] | None = attrs.field(init=False, default=None)
    _effect: bool = attrs.field(init=False, default=False)
    _failed: bool = attrs.field(init=False, default=False)
    _committed: int = attrs.field(init=False, default=0)
    _last_situation: tuple | None = attrs.field(init=False, default=None)
    _last_option: str | None = attrs.field(init=False, default=None)
    #: decisions made monitored / unmonitored over the run
    monitored: int = attrs.field(init=False, default=0)
    unmonitored: int = attrs.field(init=False, default=0)
    #: the last answer: option -> (lower, upper, event type used), and the non-dominated set
    last_intervals: dict[str, tuple[float, float, Hashable]] = attrs.field(init=False,
                                                                          factory=dict)
    last_set: tuple[str, ...] = attrs.field(init=False, default=())

    def __attrs_post_init__(self) -> None:
        if not 0.0 < self.confidence < 1.0:
            raise ValueError(f"confidence must be in (0, 1), got {self.confidence}")
        if self.tie_break not in TIE_BREAKS:
            raise ValueError(f"tie_break must be one of {', '.join(TIE_BREAKS)}, got "
                             f"{self.tie_break!r}")
        if self.min_evidence < 1 or self.commit < 1:
            raise ValueError("min_evidence and commit must be at least 1")
        self._disc = Discretiser(self.state, self.state_key, where=f"learner {self.name}: state")

    # --- protocol -----------------------------------------------------------------------------

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = UniformStream(rng)
        self.counts = {}
        self.monitored = self.unmonitored = 0
        self.release()

    def release(self) -> None:
        self._pending = None
        self._effect = False
        self._failed = False
        self._committed = 0
        self._last_situation = self._last_option = None

    def feedback(self, reward: float = 0.0, *, failure: bool = False) -> None:
        if failure:
            self._effect = False
            self._failed = True
        elif reward > 0.0 and not self._failed:
            self._effect = True

    def end_trial(self, outcome: Mapping[str, float]) -> None:
        self._record(None)
        self.release()

    def choose(self, observation: Mapping[str, Any]) -> str:
        self._record(observation)
        if self._committed > 0 and self._last_option is not None:
            self._committed -= 1
            self.unmonitored += 1
            self.last_criterion = "unmonitored"
            self._pending = (self._last_situation, self._last_option)
            return self._last_option
        situation = self._situation(observation)
        option = self.request(situation)
        lo = self.last_intervals[option][0]
        self.monitored += 1
        self.last_criterion = "monitored"
        if lo >= self.monitor_threshold:
            self._committed = self.commit - 1
        self._last_situation, self._last_option = situation, option
        self._pending = (situation, option)
        return option

    def settle(self) -> None:
        """Count the outcome of the last choice now (feedback since it decides the effect)."""
        self._record(None)

    # --- the statistics -----------------------------------------------------------------------

    def _situation(self, observation: Mapping[str, Any]) -> tuple:
        s = self._disc(observation)
        return s if isinstance(s, tuple) else (s,)

    def _record(self, observation: Mapping[str, Any] | None) -> None:
        if self._pending is None:
            self._failed = False
            return
        situation, option = self._pending
        if self.effect_key and observation is not None:
            effect = bool(observation.get(self.effect_key, False))
        else:
            effect = self._effect
        for k in range(len(situation) + 1):
            cell = self.counts.setdefault((situation[:k], option), [0, 0])
            cell[0] += 1
            cell[1] += effect
        self._pending = None
        self._effect = False
        self._failed = False

    def interval(self, situation: Sequence[Hashable], option: str
                 ) -> tuple[float, float, tuple]:
        """(lower, upper, event type) for ``option`` on the most specific event type with
        evidence (P3 §2; [0, 1] and the empty type without any)."""
        situation = tuple(situation)
        for k in range(len(situation), -1, -1):
            cell = self.counts.get((situation[:k], option))
            if cell is not None and cell[0] >= self.min_evidence:
                lo, hi = wilson_interval(cell[1], cell[0], self.confidence)
                return lo, hi, situation[:k]
        return NO_EVIDENCE[0], NO_EVIDENCE[1], ()

    def request(self, situation: Sequence[Hashable], options: Sequence[str] | None = None
                ) -> str:
        """A choice request (§2): the non-dominated set of ``options`` in ``situation``, and
        one action of it. Fills :attr:`last_intervals` and :attr:`last_set`."""
        options = self.options if options is None else tuple(options)
        intervals = {o: self.interval(situation, o) for o in options}
        chosen = non_dominated({o: (lo, hi) for o, (lo, hi, _t) in intervals.items()})
        self.last_intervals = intervals
        self.last_set = tuple(chosen)
        if self.tie_break == "random":
            keys = [0] * len(chosen)
        elif self.tie_break == "upper":
            keys = [(intervals[o][1], intervals[o][0]) for o in chosen]
        elif self.tie_break == "likelihood":
            keys = [(self._frequency(situation, o, intervals[o][2]),) for o in chosen]
        else:  # "specific": an action without evidence answers from the empty event type
            keys = [len(intervals[o][2]) for o in chosen]
        best = max(keys)
        ties = [o for o, k in zip(chosen, keys) if k == best]
        option = ties[int(self._rng.random() * len(ties))] if len(ties) > 1 else ties[0]
        lo, hi, _t = intervals[option]
        self.last_values = (("lower", lo), ("upper", hi), ("set", float(len(chosen))))
        return option

    def _frequency(self, situation, option, event_type) -> float:
        cell = self.counts.get((event_type, option))
        return 0.5 if not cell or not cell[0] else cell[1] / cell[0]

    def evidence(self, situation: Sequence[Hashable], option: str) -> tuple[int, int]:
        """(instances, instances with the effect) of ``option`` in exactly this event type."""
        cell = self.counts.get((tuple(situation), option))
        return (0, 0) if cell is None else (cell[0], cell[1])

    # --- state --------------------------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        last = self._last_option
        return {
            "counts": [[to_plain(t), o, c[0], c[1]] for (t, o), c in self.counts.items()],
            "rng": self._rng.state(),
            "pending": None if self._pending is None else
            [to_plain(self._pending[0]), self._pending[1]],
            "effect": self._effect,
            "failed": self._failed,
            "committed": self._committed,
            "last": None if last is None else [to_plain(self._last_situation), last],
            "monitored": self.monitored,
            "unmonitored": self.unmonitored,
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self.counts = {(_tuple(t), str(o)): [int(n), int(s)] for t, o, n, s in state["counts"]}
        self._rng.load(state["rng"])
        p = state["pending"]
        self._pending = None if p is None else (_tuple(p[0]), str(p[1]))
        self._effect = bool(state["effect"])
        self._failed = bool(state["failed"])
        self._committed = int(state["committed"])
        last = state["last"]
        self._last_situation = None if last is None else _tuple(last[0])
        self._last_option = None if last is None else str(last[1])
        self.monitored = int(state["monitored"])
        self.unmonitored = int(state["unmonitored"])

    def describe(self) -> str:
        general = {o: c for (t, o), c in self.counts.items() if t == ()}
        parts = [f"{o}: {c[1]}/{c[0]}" for o, c in general.items()]
        return (f"statistical planner ({self.confidence:.0%} Wilson): "
                f"{len(self.counts)} event-type counts; overall {', '.join(parts) or 'none'}; "
                f"{self.monitored} monitored, {self.unmonitored} unmonitored decisions")

    @classmethod
    def conformance_params(cls) -> dict[str, Any]:
        return {"state": [["x", [0.5]], ["flag", []]]}

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return [{"x": float(rng.random()), "flag": bool(rng.random() < 0.5)} for _ in range(6)]


def _tuple(value: Any) -> tuple:
    v = from_plain(value)
    return v if isinstance(v, tuple) else (v,)
