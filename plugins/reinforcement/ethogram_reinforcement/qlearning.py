"""Tabular 1-step Q-learning (P3 §3.2, Fig. 1) as a decision-point learner.

The table is a plain dict ``state -> list of action values`` (DESIGN.md: plain Python beats
per-agent numpy indexing by ~8x at this size). A decision point gives the learner a state (from
the observation, see :mod:`ethogram_reinforcement.discretise`), rewards arrive through
``feedback`` between decisions and are summed, and the 1-step update of the previous decision
is made when the next state is seen, i.e. at the next ``choose`` (or at ``end_trial``, where the
trial's end is terminal: ``U(y) = 0``).

Exploration is the paper's: "follow f with probability p and choose a random action
otherwise" (Fig. 1, step 2); greedy ties are broken uniformly at random ("ties are broken
arbitrarily", §3.2).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from ethogram.errors import UserError
from ethogram.learner import Learner

from ethogram_reinforcement._random import UniformStream
from ethogram_reinforcement._settings import SceneSettings
from ethogram_reinforcement.discretise import Discretiser, from_plain, to_plain

__all__ = ["TabularLearner", "QLearner", "MonolithicQ", "greedy", "table_to_plain",
           "table_from_plain", "activations"]

#: P3 Fig. 1 / §3.5: "with probability p (e.g., p = 0.9) the system chooses the action
#: consistent with its policy"
POLICY_PROBABILITY = 0.9


def greedy(row: list[float], rng: UniformStream | np.random.Generator) -> int:
    """Index of the largest value; ties broken uniformly at random (``rng.random()``)."""
    best = max(row)
    first = row.index(best)
    if row.count(best) == 1:
        return first
    ties = [i for i, v in enumerate(row) if v == best]
    return ties[int(rng.random() * len(ties))]


def table_to_plain(table: Mapping[Hashable, list[float]]) -> list[list[Any]]:
    """A Q table as JSON data: ``[[state, [values...]], ...]`` in insertion order."""
    return [[to_plain(s), list(row)] for s, row in table.items()]


def table_from_plain(data: Any) -> dict[Hashable, list[float]]:
    """Inverse of :func:`table_to_plain`."""
    return {from_plain(s): [float(v) for v in row] for s, row in data}


def activations(observation: Mapping[str, Any], keys: tuple[str, ...], where: str
                ) -> tuple[int, ...]:
    """The goal activation bits g^i (P3 eq. 12) read from ``observation[key]`` for each key."""
    try:
        return tuple(1 if observation[k] else 0 for k in keys)
    except KeyError as exc:
        raise UserError(f"{where}: observation has no goal activation {exc.args[0]!r}; it has "
                        f"{', '.join(sorted(map(str, observation))) or 'no keys'}") from None


def _probability(name: str, value: float) -> None:
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} must be a probability in [0, 1], got {value}")


@attrs.define(eq=False)
class TabularLearner(SceneSettings, Learner):
    """What every tabular learner of this plugin shares: parameters, state, rng, the table.

    Subclasses implement :meth:`choose` and the update rule.
    """

    name: ClassVar[str] = "_tabular"

    #: learning rate alpha (P3 eq. 7)
    alpha: float = 0.5
    #: temporal discount gamma (P3 eq. 2)
    gamma: float = 0.9
    #: probability of following the policy; random action otherwise (P3 Fig. 1)
    p: float = POLICY_PROBABILITY
    #: initial action value of unseen state-action pairs (P3 Fig. 1: "e.g., uniformly zero")
    initial: float = 0.0
    #: the discretiser: (observation key, bin edges) pairs; empty: ``observation[state_key]``
    state: list[Any] = attrs.field(factory=list)
    #: the observation key read as the state when ``state`` is empty
    state_key: str = "state"
    #: reward a ``feedback(failure=True)`` counts as
    failure_reward: float = -1.0
    #: whether the end of a trial is terminal (no bootstrapping past it)
    terminal_on_end: bool = True

    _disc: Callable[[Mapping[str, Any]], Hashable] = attrs.field(init=False, default=None)
    _rng: UniformStream = attrs.field(init=False, factory=UniformStream)
    #: the Q table: state -> one value per option
    q: dict[Hashable, list[float]] = attrs.field(init=False, factory=dict)
    _prev_state: Hashable | None = attrs.field(init=False, default=None)
    _prev_action: int = attrs.field(init=False, default=-1)
    _reward: float = attrs.field(init=False, default=0.0)
    #: decisions and updates made over the run
    decisions: int = attrs.field(init=False, default=0)

    def __attrs_post_init__(self) -> None:
        _probability("p", self.p)
        _probability("gamma", self.gamma)
        if not 0.0 < self.alpha <= 1.0:
            raise ValueError(f"alpha must be in (0, 1], got {self.alpha}")
        self._disc = Discretiser(self.state, self.state_key, where=f"learner {self.name}: state")

    # --- protocol -----------------------------------------------------------------------------

    def observes(self) -> tuple[str, ...]:
        """The keys the ``state`` features read, and the ``goals`` of learners with goals."""
        features = Discretiser(self.state, self.state_key).keys()
        return tuple(dict.fromkeys((*features, *getattr(self, "goals", ()),
                                    *getattr(self, "goal_rewards", ()))))

    def bind(self, options):
        super().bind(options)
        if not self.options:
            raise ValueError(f"learner {self.name} needs at least one option")
        self._n = len(self.options)

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = UniformStream(rng)
        self.q = {}
        self.decisions = 0
        self.release()

    def release(self) -> None:
        self._prev_state = None
        self._prev_action = -1
        self._reward = 0.0

    def feedback(self, reward: float = 0.0, *, failure: bool = False) -> None:
        self._reward += self.failure_reward if failure else float(reward)

    def end_trial(self, outcome: Mapping[str, float]) -> None:
        if self._prev_state is not None and self.terminal_on_end:
            self._update(self._prev_state, self._prev_action, self._reward, None)
        self.release()

    # --- helpers ------------------------------------------------------------------------------

    def state_of(self, observation: Mapping[str, Any]) -> Hashable:
        """The discrete state this learner sees in ``observation``."""
        return self._disc(observation)

    def row(self, state: Hashable) -> list[float]:
        """The action values of ``state`` (created at ``initial`` on first sight)."""
        row = self.q.get(state)
        if row is None:
            row = self.q[state] = [self.initial] * self._n
        return row

    def value(self, state: Hashable | None) -> float:
        """``U(y) = max_b Q(y, b)``; 0 for the terminal ``None``."""
        if state is None:
            return 0.0
        row = self.q.get(state)
        return self.initial if row is None else max(row)

    def explore(self, row: list[float]) -> int:
        """P3 Fig. 1 step 2: the policy action with probability ``p``, else a random one."""
        rng = self._rng
        if rng.random() < self.p:
            self.last_criterion = "greedy"
            return greedy(row, rng)
        self.last_criterion = "random"
        return int(rng.random() * len(row))

    def _update(self, state: Hashable, action: int, reward: float, next_state: Hashable | None
                ) -> None:
        row = self.row(state)
        row[action] += self.alpha * (reward + self.gamma * self.value(next_state) - row[action])

    # --- state --------------------------------------------------------------------------------

    def _base_state(self) -> dict[str, Any]:
        return {
            "q": table_to_plain(self.q),
            "rng": self._rng.state(),
            "prev_state": None if self._prev_state is None else [to_plain(self._prev_state)],
            "prev_action": self._prev_action,
            "reward": self._reward,
            "decisions": self.decisions,
            # not needed to continue: what the table's columns are, for ``ethogram view``
            "options": list(getattr(self, "options", ())),
        }

    def _load_base(self, state: Mapping[str, Any]) -> None:
        self.q = table_from_plain(state["q"])
        self._rng.load(state["rng"])
        prev = state["prev_state"]
        self._prev_state = None if prev is None else from_plain(prev[0])
        self._prev_action = int(state["prev_action"])
        self._reward = float(state["reward"])
        self.decisions = int(state["decisions"])

    def state_dict(self) -> dict[str, Any]:
        return self._base_state()

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self._load_base(state)

    @classmethod
    def conformance_params(cls) -> dict[str, Any]:
        return {"state": [["x", [0.5]], ["flag", []]]}

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return [{"x": float(rng.random()), "flag": bool(rng.random() < 0.5)} for _ in range(6)]


@attrs.define(eq=False)
class QLearner(TabularLearner):
    """1-step Q-learning (P3 Fig. 1) choosing among the decision point's options."""

    name: ClassVar[str] = "q_learning"

    def choose(self, observation: Mapping[str, Any]) -> str:
        # the hot path: the update, row lookup and exploration of Fig. 1 inlined
        s = self._disc(observation)
        q = self.q
        row = q.get(s)
        if row is None:
            row = q[s] = [self.initial] * self._n
        prev = self._prev_state
        if prev is not None:
            prow = q.get(prev)
            if prow is None:
                prow = q[prev] = [self.initial] * self._n
            b = self._prev_action
            prow[b] += self.alpha * (self._reward + self.gamma * max(row) - prow[b])
        rng = self._rng
        if rng.random() < self.p:
            best = max(row)
            a = row.index(best)
            if row.count(best) > 1:
                ties = [i for i, v in enumerate(row) if v == best]
                a = ties[int(rng.random() * len(ties))]
            self.last_criterion = "greedy"
        else:
            a = int(rng.random() * self._n)
            self.last_criterion = "random"
        self.last_values = (("Q", row[a]),)
        self._prev_state, self._prev_action, self._reward = s, a, 0.0
        self.decisions += 1
        return self.options[a]

    def policy(self, state: Hashable) -> int:
        """The greedy action index of ``state`` (ties: lowest index), without exploring."""
        row = self.q.get(state)
        return 0 if row is None else row.index(max(row))

    def describe(self) -> str:
        return (f"Q-learning: {len(self.q)} states x {getattr(self, '_n', 0)} options, "
                f"{self.decisions} decisions")


@attrs.define(eq=False)
class MonolithicQ(QLearner):
    """Monolithic Q over world state x goal activations (P3 §4.1: |S| 2^n |A| values).

    ``goals`` names the observation keys of the goal activations; they are appended to the
    discretised world state, so the table grows exponentially in the number of goals.
    """

    name: ClassVar[str] = "monolithic_q"

    #: observation keys of the binary goal activations g^i
    goals: list[str] = attrs.field(factory=list)

    def __attrs_post_init__(self) -> None:
        super().__attrs_post_init__()
        self._disc = _WithGoals(self._disc, tuple(self.goals), f"learner {self.name}: goals")

    @classmethod
    def conformance_params(cls) -> dict[str, Any]:
        return {"state": [["x", [0.5]]], "goals": ["food", "water"]}

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return [{"x": float(rng.random()), "food": bool(rng.random() < 0.5),
                 "water": bool(rng.random() < 0.5)} for _ in range(6)]


@attrs.frozen
class _WithGoals:
    """A state discretiser extended with goal activations (a class, not a closure, so that
    the learner pickles)."""

    world: Any
    keys: tuple[str, ...]
    where: str

    def __call__(self, obs: Mapping[str, Any]) -> tuple[Any, Any]:
        return self.world(obs), activations(obs, self.keys, self.where)
