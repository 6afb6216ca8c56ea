"""Multiple goal tasks: modular Q with merging arbiters, and the hybrid (P3 §4.3–4.7).

One Q module per goal learns, every step and whether its goal is active or not, from that
goal's reward only (§4.3). A *merging arbiter* turns the modules' action values for the current
state and activation vector into global action values, and the learner acts greedily on them
(with probability p, else at random):

* :class:`NearestNeighbour` — Q_nn(x, g, a) = max_i Q_i(x, a) g^i (eqs. 19–20);
* :class:`GreatestMass` — Q_gm(x, g, a) = sum_i Q_i(x, a) g^i (eqs. 21–22);
* :class:`LookaheadNearestNeighbour` — LANN (§4.5): for every first action, a mental
  simulation with a predictive model following the nearest-neighbour policy until every active
  goal is achieved, ignoring new activations, sums the discounted rewards (eq. 24); the model
  and the goal rewards are learned from experience (deterministic world assumed, §4.5).

:class:`HybridQ` adds a monolithic Q over (x, g) and picks whichever of the two proposed
actions has the larger global action-value estimate; with nearest neighbour, which
underestimates, the monolithic part eventually dominates (§4.7).

Why these are *learners*, not kernel :class:`~ethogram.Arbiter` s: P3's arbiter merges action
values to choose the robot's next action — at a decision point, among options. A kernel
Arbiter picks among behaviours' proposed commands. :class:`QMergingArbiter` bridges the two:
a kernel-conformant Arbiter that owns a modular learner and gives control to the proposing
behaviour with the highest merged value (see the plugin README, "How the merging arbiters fit
the kernel").
"""

from __future__ import annotations

import abc
from collections.abc import Hashable, Mapping, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np

from ethogram.arbiter import Arbiter
from ethogram.behavior import Behavior
from ethogram.types import BehaviorKind, Command, Decision, LearnerChoice, Suppression

from ethogram_reinforcement.discretise import from_plain, to_plain
from ethogram_reinforcement.qlearning import (
    TabularLearner,
    activations,
    greedy,
    table_from_plain,
    table_to_plain,
)

__all__ = [
    "MergingArbiter",
    "NearestNeighbour",
    "GreatestMass",
    "LookaheadNearestNeighbour",
    "MERGERS",
    "ModularQ",
    "HybridQ",
    "QMergingArbiter",
]


class MergingArbiter(abc.ABC):
    """Merges goal modules' action values into global ones (P3 §4.3: "merging action-values
    from the individual modules")."""

    name: ClassVar[str]

    @abc.abstractmethod
    def merge(self, learner: ModularQ, state: Hashable, active: Sequence[int]) -> list[float]:
        """One global action-value estimate per option."""


class NearestNeighbour(MergingArbiter):
    """Eq. 20: Q_nn(x, g, a) = max_i [Q_i(x, a) g^i]."""

    name = "nearest_neighbour"

    def merge(self, learner, state, active):
        n = learner._n
        out = [0.0] * n
        first = True
        for q, on in zip(learner.modules, active):
            if not on:
                continue
            row = q.get(state)
            if row is None:
                row = learner._blank
            if first:
                out = list(row)
                first = False
            else:
                for a in range(n):
                    if row[a] > out[a]:
                        out[a] = row[a]
        return out


class GreatestMass(MergingArbiter):
    """Eq. 22: Q_gm(x, g, a) = sum_i Q_i(x, a) g^i."""

    name = "greatest_mass"

    def merge(self, learner, state, active):
        n = learner._n
        out = [0.0] * n
        for q, on in zip(learner.modules, active):
            if on:
                row = q.get(state) or learner._blank
                for a in range(n):
                    out[a] += row[a]
        return out


class LookaheadNearestNeighbour(MergingArbiter):
    """LANN (§4.5): Q_lann((x, g), a) = SV~(p_a^nn), eq. 24, by mental simulation.

    The path starts with action a and then follows f_nn until every active goal is achieved
    (ĝ of eq. 25: goals stay active until achieved, new activations ignored). A transition
    the model has never seen, or the horizon, ends the path and the remainder is estimated by
    V_nn (eq. 26). The model is deterministic, so a path that comes back to a (state,
    activations) pair it has visited cycles for ever under f_nn and earns nothing more: it is
    cut there.
    """

    name = "lann"

    def __init__(self, horizon: int = 64) -> None:
        self.horizon = horizon
        self._nn = NearestNeighbour()

    def merge(self, learner, state, active):
        gamma = learner.gamma
        model = learner.model
        rewards = learner.goal_states
        n = learner._n
        memo: dict[tuple[Hashable, tuple[int, ...]], tuple[int, float]] = {}
        out = [0.0] * n
        for a in range(n):
            g = list(active)
            total, discount, x, b = 0.0, 1.0, state, a
            seen = set()
            for _step in range(self.horizon):
                y = model.get((x, b))
                if y is None:  # unknown: estimate the rest of the path by V_nn
                    total += discount * learner._nn_action_value(x, g, b)
                    break
                for i, on in enumerate(g):
                    if on:
                        r = rewards[i].get(y)
                        if r is not None:
                            total += discount * r
                            g[i] = 0
                discount *= gamma
                x = y
                key = (x, tuple(g))
                if not any(g) or key in seen:  # done, or f_nn cycles: no more reward
                    break
                seen.add(key)
                found = memo.get(key)
                if found is None:
                    values = self._nn.merge(learner, x, g)
                    best = max(values)
                    found = memo[key] = (values.index(best), best)
                b = found[0]
            else:
                total += discount * self._nn_value(learner, x, g, memo)
            out[a] = total
        return out

    def _nn_value(self, learner, x, g, memo) -> float:
        key = (x, tuple(g))
        found = memo.get(key)
        if found is None:
            values = self._nn.merge(learner, x, g)
            best = max(values)
            found = memo[key] = (values.index(best), best)
        return found[1]


#: merging strategies by name
MERGERS: dict[str, type[MergingArbiter]] = {
    m.name: m for m in (NearestNeighbour, GreatestMass, LookaheadNearestNeighbour)}


@attrs.define(eq=False)
class ModularQ(TabularLearner):
    """One Q module per goal, merged by a merging arbiter (P3 §4.3–4.5).

    Per-goal rewards (P3 footnote 7: "rewards can be distinguished by the goals that generated
    them") come from, in order of preference: the observation keys ``goal_rewards`` (each
    goal's R^i(x) of eq. 11 for the state reached — whether the goal is active or not, so that
    modules learn "regardless of whether a module's goal is active", §4.3); else a goal whose
    activation fell from 1 to 0 was achieved (eq. 14) and earns ``goal_values[i]`` or, without
    ``goal_values``, an equal share of the rewards fed back since the last decision.

    With ``goal_terminal`` (default), reaching its goal ends a module's task: its target there
    is the reward alone, so Q_i estimates the value of achieving goal i once, c^i gamma^d —
    "an accurate action-value function for its goal" (§4.5) — rather than of visiting it again
    and again.
    """

    name: ClassVar[str] = "modular_q"

    #: observation keys of the goal activations g^i (one module per goal)
    goals: list[str] = attrs.field(factory=list)
    #: merging strategy: "nearest_neighbour", "greatest_mass" or "lann"
    merge: str = "nearest_neighbour"
    #: observation keys carrying each goal's reward (optional)
    goal_rewards: list[str] = attrs.field(factory=list)
    #: reward c^i of each goal, paid when its activation drops (optional)
    goal_values: list[float] = attrs.field(factory=list)
    #: LANN's simulation horizon (steps)
    horizon: int = 64
    #: reaching its goal is terminal for a module (no bootstrapping past it)
    goal_terminal: bool = True

    #: the modules' Q tables
    modules: list[dict[Hashable, list[float]]] = attrs.field(init=False, factory=list)
    #: LANN's learned predictive model: (state, action) -> next state
    model: dict[tuple[Hashable, int], Hashable] = attrs.field(init=False, factory=dict)
    #: per goal: state -> reward observed on entering it while the goal was active
    goal_states: list[dict[Hashable, float]] = attrs.field(init=False, factory=list)
    _prev_active: tuple[int, ...] = attrs.field(init=False, default=())

    def __attrs_post_init__(self) -> None:
        super().__attrs_post_init__()
        if not self.goals:
            raise ValueError(f"{self.name}: goals must name at least one observation key of a "
                             f"goal activation")
        for what in ("goal_rewards", "goal_values"):
            given = getattr(self, what)
            if given and len(given) != len(self.goals):
                raise ValueError(f"{what} must have one entry per goal ({len(self.goals)}), "
                                 f"got {len(given)}")
        if self.merge not in MERGERS:
            raise ValueError(f"merge must be one of {', '.join(MERGERS)}, got {self.merge!r}")
        self._merger = (LookaheadNearestNeighbour(self.horizon) if self.merge == "lann"
                        else MERGERS[self.merge]())
        self._nn = NearestNeighbour()
        self._keys = tuple(self.goals)
        self._where = f"learner {self.name}: goals"

    def bind(self, options):
        super().bind(options)
        self._blank = [self.initial] * self._n
        if len(self.modules) != len(self.goals):
            self.modules = [{} for _ in self.goals]
            self.goal_states = [{} for _ in self.goals]

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self.modules = [{} for _ in self.goals]
        self.goal_states = [{} for _ in self.goals]
        self.model = {}

    def release(self) -> None:
        super().release()
        self._prev_active = ()

    # --- learning -----------------------------------------------------------------------------

    def _shares(self, observation: Mapping[str, Any], active: tuple[int, ...]) -> list[float]:
        if self.goal_rewards:
            return [float(observation[k]) for k in self.goal_rewards]
        dropped = [i for i, (was, now) in enumerate(zip(self._prev_active, active))
                   if was and not now]
        shares = [0.0] * len(self.goals)
        if dropped:
            for i in dropped:
                shares[i] = (self.goal_values[i] if self.goal_values
                             else self._reward / len(dropped))
        return shares

    def _learn(self, observation: Mapping[str, Any], s: Hashable, active: tuple[int, ...]
               ) -> None:
        prev, a = self._prev_state, self._prev_action
        if prev is None:
            return
        shares = self._shares(observation, active)
        self.model[(prev, a)] = s
        alpha, gamma, blank, terminal = self.alpha, self.gamma, self._blank, self.goal_terminal
        for i, q in enumerate(self.modules):
            row = q.get(prev)
            if row is None:
                row = q[prev] = list(blank)
            r = shares[i]
            if r:
                self.goal_states[i][s] = r
            if r and terminal:
                row[a] += alpha * (r - row[a])
                continue
            nxt = q.get(s)
            future = max(nxt) if nxt is not None else self.initial
            row[a] += alpha * (r + gamma * future - row[a])
        self._learn_global(prev, a, s, shares)

    def _learn_global(self, prev, a, s, shares) -> None:
        """Hook for the hybrid's monolithic component."""

    def _nn_action_value(self, state: Hashable, active: Sequence[int], action: int) -> float:
        return self._nn.merge(self, state, active)[action]

    def merged(self, observation: Mapping[str, Any]) -> list[float]:
        """The global action values the merging arbiter gives for ``observation``."""
        return self._merger.merge(self, self._disc(observation),
                                  activations(observation, self._keys, self._where))

    # --- deciding -----------------------------------------------------------------------------

    def choose(self, observation: Mapping[str, Any]) -> str:
        return self.options[self.choose_index(observation)]

    def choose_index(self, observation: Mapping[str, Any],
                     allowed: Sequence[int] | None = None) -> int:
        """Learn from the last step, then pick an option index (among ``allowed``)."""
        s = self._disc(observation)
        active = activations(observation, self._keys, self._where)
        self._learn(observation, s, active)
        a = self._decide(s, active, allowed)
        self._prev_state, self._prev_action, self._prev_active = s, a, active
        self._reward = 0.0
        self.decisions += 1
        return a

    def _decide(self, s, active, allowed) -> int:
        rng = self._rng
        if rng.random() >= self.p:
            self.last_criterion = "random"
            if allowed is None:
                return int(rng.random() * self._n)
            return allowed[int(rng.random() * len(allowed))]
        values = self._merger.merge(self, s, active)
        a = _best(values, allowed, rng)
        self.last_criterion = self._merger.name
        self.last_values = (("Q", values[a]),)
        return a

    # --- state --------------------------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        state = self._base_state()
        state.update({
            "modules": [table_to_plain(q) for q in self.modules],
            "model": [[to_plain(s), a, to_plain(y)] for (s, a), y in self.model.items()],
            "goal_states": [[[to_plain(s), r] for s, r in g.items()] for g in self.goal_states],
            "prev_active": list(self._prev_active),
        })
        return state

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self._load_base(state)
        self.modules = [table_from_plain(q) for q in state["modules"]]
        self.model = {(from_plain(s), int(a)): from_plain(y) for s, a, y in state["model"]}
        self.goal_states = [{from_plain(s): float(r) for s, r in g} for g in state["goal_states"]]
        self._prev_active = tuple(int(v) for v in state["prev_active"])

    def describe(self) -> str:
        sizes = ", ".join(f"{k}: {len(q)}" for k, q in zip(self.goals, self.modules))
        return (f"modular Q ({self.merge}): {len(self.goals)} modules (states {sizes}), "
                f"{self.decisions} decisions")

    @classmethod
    def conformance_params(cls) -> dict[str, Any]:
        return {"state": [["x", [0.5]]], "goals": ["food", "water"]}

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return [{"x": float(rng.random()), "food": bool(rng.random() < 0.5),
                 "water": bool(rng.random() < 0.5)} for _ in range(8)]


def _best(values: list[float], allowed: Sequence[int] | None, rng: np.random.Generator) -> int:
    if allowed is None:
        return greedy(values, rng)
    sub = [values[i] for i in allowed]
    return allowed[greedy(sub, rng)]


@attrs.define(eq=False)
class HybridQ(ModularQ):
    """Hybrid modular / monolithic architecture (P3 §4.7).

    The modular component proposes argmax of its merged values (nearest neighbour by default,
    "for use in a hybrid architecture, the nearest neighbor strategy may be preferred"); the
    monolithic component, a Q table over (x, g) learned from the global reward
    R(x, g) = sum_i R^i(x) g^i (eq. 13, from the same per-goal rewards), proposes its
    greedy action; the arbiter takes the proposal with the higher global action-value estimate
    (ties go to the modular proposal, which is the better one early on).
    """

    name: ClassVar[str] = "hybrid_q"

    #: the monolithic component's table: (state, activations) -> values
    mono: dict[Hashable, list[float]] = attrs.field(init=False, factory=dict)
    #: how often each component's proposal was taken
    taken: dict[str, int] = attrs.field(init=False, factory=lambda: {"modular": 0, "monolithic": 0})

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self.mono = {}
        self.taken = {"modular": 0, "monolithic": 0}

    def _learn_global(self, prev, a, s, shares) -> None:
        key, nxt = (prev, self._prev_active), (s, self._active_now)
        row = self.mono.get(key)
        if row is None:
            row = self.mono[key] = list(self._blank)
        following = self.mono.get(nxt)
        future = max(following) if following is not None else self.initial
        # the global reward R(x, g) = sum_i R^i(x) g^i (eq. 13), g before the step
        r = sum(v for v, on in zip(shares, self._prev_active) if on)
        row[a] += self.alpha * (r + self.gamma * future - row[a])

    def choose_index(self, observation, allowed=None):
        self._active_now = activations(observation, self._keys, self._where)
        return super().choose_index(observation, allowed)

    def _decide(self, s, active, allowed) -> int:
        rng = self._rng
        if rng.random() >= self.p:
            self.last_criterion = "random"
            if allowed is None:
                return int(rng.random() * self._n)
            return allowed[int(rng.random() * len(allowed))]
        modular = self._merger.merge(self, s, active)
        a_mod = _best(modular, allowed, rng)
        mono = self.mono.get((s, active)) or self._blank
        a_mono = _best(mono, allowed, rng)
        if mono[a_mono] > modular[a_mod]:
            self.taken["monolithic"] += 1
            self.last_criterion = "monolithic"
            self.last_values = (("Q_mono", mono[a_mono]), ("Q_mod", modular[a_mod]))
            return a_mono
        self.taken["modular"] += 1
        self.last_criterion = "modular"
        self.last_values = (("Q_mono", mono[a_mono]), ("Q_mod", modular[a_mod]))
        return a_mod

    def state_dict(self) -> dict[str, Any]:
        state = super().state_dict()
        state["mono"] = [[to_plain(s), list(g), list(row)] for (s, g), row in self.mono.items()]
        state["taken"] = dict(self.taken)
        return state

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        super().load_state_dict(state)
        self.mono = {(from_plain(s), tuple(int(v) for v in g)): [float(v) for v in row]
                     for s, g, row in state["mono"]}
        self.taken = {str(k): int(v) for k, v in state["taken"].items()}

    def describe(self) -> str:
        return (f"hybrid Q: {super().describe()}; monolithic {len(self.mono)} states; "
                f"proposals taken {self.taken}")


# --- a kernel Arbiter over behaviours --------------------------------------------------------


@attrs.define(eq=False)
class QMergingArbiter(Arbiter):
    """A kernel Arbiter whose choice among proposing behaviours is a modular Q learner's.

    Every control cycle, the behaviours that propose a command are the candidate actions; the
    owned :class:`ModularQ` (or :class:`HybridQ` when ``hybrid``) learns from the step just
    made and gives control to the candidate with the highest merged value (random with
    probability 1 - p). The controller resets and checkpoints the learner (it is listed by
    :meth:`learners`), but does not feed it rewards — those come from the observation:
    ``goal_rewards`` keys, or activation drops worth ``goal_values``.
    """

    name: ClassVar[str] = "q_merging"

    goals: list[str] = attrs.field(factory=list)
    merge: str = "nearest_neighbour"
    hybrid: bool = False
    goal_rewards: list[str] = attrs.field(factory=list)
    goal_values: list[float] = attrs.field(factory=list)
    state: list[Any] = attrs.field(factory=list)
    state_key: str = "state"
    alpha: float = 0.5
    gamma: float = 0.9
    p: float = 0.9
    learner_name: str = "q_merging"

    learner: ModularQ = attrs.field(init=False, default=None)
    _cache: dict[tuple[int, tuple[bool, ...]], Decision] = attrs.field(init=False, factory=dict)
    _none: Decision = attrs.field(init=False, factory=lambda: Decision(None))
    #: the learner's choices of the last select, for the trace (see ``Arbiter.choices``)
    choices: tuple[LearnerChoice, ...] = attrs.field(init=False, default=())
    _said: tuple[int, str] | None = attrs.field(init=False, default=None)

    def __attrs_post_init__(self) -> None:
        cls = HybridQ if self.hybrid else ModularQ
        self.learner = cls(goals=self.goals, merge=self.merge, goal_rewards=self.goal_rewards,
                           goal_values=self.goal_values, state=self.state,
                           state_key=self.state_key, alpha=self.alpha, gamma=self.gamma,
                           p=self.p)

    def bind(self, behaviors: Mapping[str, Behavior]) -> None:
        super().bind(behaviors)
        self.learner.bind(self.order)
        self._cache = {}
        self._allowed: list[int] = []

    def learners(self):
        return {self.learner_name: self.learner}

    def reset(self, rng: np.random.Generator) -> None:
        self.learner.release()
        self._said = None
        self.choices = ()

    def select(self, observation, active, proposals) -> Decision:
        allowed = self._allowed
        allowed.clear()
        for i, p in enumerate(proposals):
            if p is not None:
                allowed.append(i)
        if not allowed:
            self.choices = ()
            return self._none
        learner = self.learner
        winner = learner.choose_index(observation, allowed)
        said = self._said
        if said is None or said[0] != winner or said[1] != learner.last_criterion:
            # a choice, reported in the trace (not the cycles the same one is made again)
            self._said = (winner, learner.last_criterion)
            self.choices = (LearnerChoice(self.learner_name, self.order[winner],
                                          learner.last_criterion, learner.last_values),)
        elif self.choices:
            self.choices = ()
        key = (winner, tuple(p is not None for p in proposals))
        decision = self._cache.get(key)
        if decision is None:
            name = self.order[winner]
            decision = self._cache[key] = Decision(name, tuple(
                Suppression(self.order[i], name, "suppressed") for i in allowed if i != winner))
        return decision

    @classmethod
    def conformance_case(cls):
        arbiter = cls(goals=["food", "water"], goal_values=[1.0, 1.0], state=[["x", [0.5]]])
        arbiter.learner.reset(np.random.default_rng(0))
        behaviors = {n: _Probe() for n in ("to_food", "to_water", "wander")}
        rng = np.random.default_rng(0)
        observations = [{"x": float(rng.random()), "food": bool(rng.random() < 0.5),
                         "water": bool(rng.random() < 0.5)} for _ in range(6)]
        return arbiter, behaviors, observations


class _Probe(Behavior):
    """A behaviour that always proposes the same command (for conformance cases)."""

    name = "probe"
    symbol = "P"
    kind = BehaviorKind.TASK

    def command(self, observation):
        return Command(0.1, 0.1)
