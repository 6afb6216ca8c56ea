"""The Lion algorithm: learning to perceive and act under perceptual aliasing (P3 §3.4–3.7).

The learner's options are split into *perceptual* actions (they change what the agent
attends to, never the world) and *overt* ones. It runs the paper's two nested cycles through
the ordinary decision-point protocol — one option per ``choose``:

* **perceptual cycle** (§3.7): after every overt action, ``cycle`` (n = 4) perceptual actions,
  each the policy's with probability ``p_perceptual`` (p' = 0.9), else random; perceptual
  action values are learned by plain 1-step Q toward the utility of the internal state they
  lead to. The internal states met — the one right after the overt action and one after each
  perceptual action — form S_t.
* **overt cycle** (§3.5): V(x_t) = max over S_t of V(s); the overt action is the policy
  decision's, argmax over S_t x A_overt of Q(s, a) (eq. 8), with probability ``p``, else random.
* **learning** (§3.6): the *lion* is the maximal decision in D_t = S_t x A_overt consistent with
  the action taken (eq. 9). When the next perceptual cycle has given V(x_{t+1}): if
  Q(lion) > r_t + gamma V(x_{t+1}) the lion is suspected inconsistent and suppressed (reset to
  ``suppressed_value``, 0.0); otherwise it gets the 1-step Q update. The other decisions of D_t
  with the action taken are moved by ``non_lion_rate`` times the lion's error, "a much lower
  learning rate and only in proportion to the error in the lion's estimate".

With ``suppress = False`` the same cycles run with a plain 1-step update of the lion and no
non-lion updates: the baseline that isolates what suppression does.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from ethogram_reinforcement.discretise import from_plain, to_plain
from ethogram_reinforcement.qlearning import (
    POLICY_PROBABILITY,
    TabularLearner,
    greedy,
    table_from_plain,
    table_to_plain,
)

__all__ = ["LionLearner", "PERCEPTUAL_CYCLE"]

#: P3 §3.7: "each perceptual cycle executes a fixed number (n = 4) of perceptual actions"
PERCEPTUAL_CYCLE = 4
#: P3 §3.6: a suspected-inconsistent lion's value is "suppressed (e.g., reset to 0.0)"
SUPPRESSED_VALUE = 0.0


@attrs.define(eq=False)
class LionLearner(TabularLearner):
    """Lion algorithm with overt and perceptual cycles (Whitehead & Ballard, P3 §3.4–3.7)."""

    name: ClassVar[str] = "lion"

    #: option names that are perceptual actions; every other option is overt
    perceptual: list[str] = attrs.field(factory=list)
    #: perceptual actions per perceptual cycle (P3 §3.7: n = 4)
    cycle: int = PERCEPTUAL_CYCLE
    #: probability of following the perceptual policy (P3 §3.7: p' = 0.9)
    p_perceptual: float = POLICY_PROBABILITY
    #: learning rate of non-lion decisions, times the lion's error ("much lower", §3.6)
    non_lion_rate: float = 0.1
    #: what non-lion decisions move by: ``"lion_error"`` (``non_lion_rate`` x the lion's error,
    #: the paper's wording) or ``"own_error"`` (a low-rate 1-step update toward the same target)
    non_lion_rule: str = "lion_error"
    #: suppress suspected-inconsistent lions (False: plain Q on the lion, the baseline)
    suppress: bool = True
    #: value a suppressed lion is reset to (P3 §3.6: 0.0)
    suppressed_value: float = SUPPRESSED_VALUE
    #: slack on "Q(lion) > r + gamma V" so that float rounding is not taken for inconsistency
    tolerance: float = 1e-9

    #: perceptual action values: state -> one value per perceptual option
    qp: dict[Hashable, list[float]] = attrs.field(init=False, factory=dict)
    _views: list[Hashable] = attrs.field(init=False, factory=list)
    _steps: int = attrs.field(init=False, default=0)
    _prev_percept: int = attrs.field(init=False, default=-1)
    _pending: list[Any] | None = attrs.field(init=False, default=None)
    #: how many lions were suppressed / updated over the run
    suppressions: int = attrs.field(init=False, default=0)
    lion_updates: int = attrs.field(init=False, default=0)

    def __attrs_post_init__(self) -> None:
        super().__attrs_post_init__()
        if self.cycle < 0:
            raise ValueError(f"cycle must be a non-negative number of perceptual actions, "
                             f"got {self.cycle}")
        if self.non_lion_rule not in ("lion_error", "own_error"):
            raise ValueError(f"non_lion_rule must be 'lion_error' or 'own_error', got "
                             f"{self.non_lion_rule!r}")
        if not 0.0 <= self.non_lion_rate <= 1.0:
            raise ValueError(f"non_lion_rate must be in [0, 1], got {self.non_lion_rate}")

    def bind(self, options):
        super(TabularLearner, self).bind(options)
        unknown = [o for o in self.perceptual if o not in self.options]
        if unknown:
            raise ValueError(f"perceptual: {unknown} are not options of this decision point "
                             f"(options: {', '.join(self.options)})")
        self._percepts = tuple(o for o in self.options if o in self.perceptual)
        self._overts = tuple(o for o in self.options if o not in self.perceptual)
        if not self._overts:
            raise ValueError("lion needs at least one overt option (not listed in 'perceptual')")
        self._n = len(self._overts)
        self._np = len(self._percepts)

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self.qp = {}
        self.suppressions = 0
        self.lion_updates = 0

    def release(self) -> None:
        super().release()
        self._views = []
        self._steps = 0
        self._prev_percept = -1
        self._pending = None

    def end_trial(self, outcome: Mapping[str, float]) -> None:
        if self._pending is not None and self.terminal_on_end:
            self._learn(0.0)
        self.release()

    # --- the cycles ---------------------------------------------------------------------------

    def choose(self, observation: Mapping[str, Any]) -> str:
        s = self._disc(observation)
        self.decisions += 1
        if self._prev_percept >= 0:  # 1-step Q for the perceptual action just taken (§3.7)
            row = self._prow(self._prev_state)
            a = self._prev_percept
            row[a] += self.alpha * (self.value(s) - row[a])
            self._prev_percept = -1
        self._views.append(s)
        if self._steps < self.cycle and self._np:
            self._steps += 1
            row = self._prow(s)
            if self._rng.random() < self.p_perceptual:
                a = greedy(row, self._rng)
                self.last_criterion = "perceive"
            else:
                a = int(self._rng.random() * self._np)
                self.last_criterion = "perceive-random"
            self._prev_state, self._prev_percept = s, a
            self.last_values = (("Qp", row[a]),)
            return self._percepts[a]
        # the perceptual cycle is over: S_t is complete
        views = list(dict.fromkeys(self._views))
        if self._pending is not None:
            self._learn(max(self.value(v) for v in views))
        if self._rng.random() < self.p:  # the policy decision, eq. 8
            best, action = None, -1
            for v in views:
                row = self.row(v)
                a = greedy(row, self._rng)
                if best is None or row[a] > best:
                    best, action = row[a], a
            self.last_criterion = "policy"
        else:
            action = int(self._rng.random() * self._n)
            self.last_criterion = "random"
        lion = max(views, key=lambda v: self.row(v)[action])  # eq. 9
        self.last_values = (("Q(lion)", self.q[lion][action]),)
        self._pending = [views, action, lion]
        self._reward = 0.0
        self._views = []
        self._steps = 0
        return self._overts[action]

    def _learn(self, next_value: float) -> None:
        """The lion rule for the pending overt decision, given V(x_{t+1}) (§3.6)."""
        views, action, lion = self._pending
        target = self._reward + self.gamma * next_value
        row = self.row(lion)
        error = target - row[action]
        if self.suppress and -error > self.tolerance:
            row[action] = self.suppressed_value
            self.suppressions += 1
        else:
            row[action] += self.alpha * error
            self.lion_updates += 1
        if self.suppress and self.non_lion_rate:
            rate = self.non_lion_rate
            if self.non_lion_rule == "lion_error":
                step = rate * error
                for v in views:
                    if v != lion:
                        self.row(v)[action] += step
            else:
                for v in views:
                    if v != lion:
                        other = self.row(v)
                        other[action] += rate * (target - other[action])
        self._pending = None

    def _prow(self, state: Hashable) -> list[float]:
        row = self.qp.get(state)
        if row is None:
            row = self.qp[state] = [self.initial] * self._np
        return row

    def policy_decision(self, views: list[Hashable]) -> tuple[Hashable, str, float]:
        """The greedy decision over ``views`` (eq. 8), without exploring: (view, action, Q)."""
        best = None
        for v in views:
            row = self.q.get(v) or [self.initial] * self._n
            a = row.index(max(row))
            if best is None or row[a] > best[2]:
                best = (v, self._overts[a], row[a])
        return best

    # --- state --------------------------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        state = self._base_state()
        pending = self._pending
        state.update({
            "qp": table_to_plain(self.qp),
            "views": [to_plain(v) for v in self._views],
            "steps": self._steps,
            "prev_percept": self._prev_percept,
            "pending": None if pending is None else
            [[to_plain(v) for v in pending[0]], pending[1], to_plain(pending[2])],
            "suppressions": self.suppressions,
            "lion_updates": self.lion_updates,
            # the columns of q and qp, for ``ethogram view``
            "overt_options": list(getattr(self, "_overts", ())),
            "perceptual_options": list(getattr(self, "_percepts", ())),
        })
        return state

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self._load_base(state)
        self.qp = table_from_plain(state["qp"])
        self._views = [from_plain(v) for v in state["views"]]
        self._steps = int(state["steps"])
        self._prev_percept = int(state["prev_percept"])
        p = state["pending"]
        self._pending = None if p is None else [[from_plain(v) for v in p[0]], int(p[1]),
                                                from_plain(p[2])]
        self.suppressions = int(state["suppressions"])
        self.lion_updates = int(state["lion_updates"])

    def describe(self) -> str:
        overt, perceptual = len(getattr(self, "_overts", ())), len(getattr(self, "_percepts", ()))
        return (f"Lion: {len(self.q)} internal states x {overt} overt actions, "
                f"{len(self.qp)} x {perceptual} perceptual; {self.lion_updates} lion updates, "
                f"{self.suppressions} suppressions")

    @classmethod
    def conformance_options(cls) -> tuple[str, ...]:
        return ("look_a", "look_b", "grab", "drop")

    @classmethod
    def conformance_params(cls) -> dict[str, Any]:
        return {"state": [["x", [0.5]], ["flag", []]], "perceptual": ["look_a", "look_b"]}
