"""The perceptive-graph learner: one agent of Davesne & Barret's hierarchy (P1 §2.5).

The kernel's :class:`~ethogram.hierarchy.Hierarchy` arbiter binds one learner to each task's
choices and calls :meth:`PerceptiveGraphLearner.choose` every control cycle while the task is
on the active path. The learner turns P1's four-step algorithm into that protocol:

1. compute the perceptive state (the tuple of fired boxes, one per choice) and find or create
   its node ``N_P`` (step 1);
2. if it is the state the current choice was taken in, keep executing that choice (step 3:
   "while the perceptive state remains unchanged and no failure due to A_i is detected");
3. otherwise the dynamics moved the agent: add the arc ``N_B -> N_P'`` if new, with
   back-propagation (step 4), then decide in ``N_P'``: the choice of maximal quality, ties
   broken by maximal branching priority (step 2).

``feedback(failure=True)`` is the hierarchy's blame (P1 §1.2: the agent whose constraint fails
while every lower agent met its own blames its decision): it adds the arc ``N_B -> P_err``.
``release()`` (a task above switched away) and ``begin_trial`` (the robot was re-placed) drop
the current choice without an arc: what happens next was not caused by it.

There is no randomness and no parameter to tune (P1 §1.2: "an heuristic which does not need
internal parameters"): exploration comes from the optimistic initial quality and sensor noise.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np
from ethogram.learner import Learner

from ethogram_perceptive_graph.areas import DEFAULT_BINS, Area
from ethogram_perceptive_graph.graph import PerceptiveGraph

__all__ = ["PerceptiveGraphLearner", "LOWER_AGENT_INPUTS", "MASTER_AGENT_INPUTS", "STATE_FORMAT"]

#: the perceptual area of the lower agents A1, A1', A2, A2' (P1 §3.2)
LOWER_AGENT_INPUTS = ("d_left", "d_forward", "d_right")
#: the perceptual area of the master agent A0 (P1 §3.2)
MASTER_AGENT_INPUTS = ("alpha", "d_left", "d_forward", "d_right")
#: version tag of :meth:`PerceptiveGraphLearner.state_dict`
STATE_FORMAT = "perceptive_graph/1"
#: the values of the ``lost`` parameter
LOST_RULES = ("priority", "delay")
_AREA_KEYS = ("inputs", "bins", "ranges", "edges", "boxes")


def _list(value: Any) -> list:
    return list(value) if value is not None else []


# on_setattr=NO_OP: attrs would otherwise run converters on every attribute write, which cost
# 60% of a decision (measured: 8.0 us -> see bench.py)
@attrs.define(eq=False, on_setattr=attrs.setters.NO_OP)
class PerceptiveGraphLearner(Learner):
    """An agent that learns which choice keeps its binary constraint, by a perceptive graph.

    Args:
        inputs: observation keys of the agent's perceptual area (``key`` or ``key[i]``);
            every choice uses this area unless ``areas`` says otherwise.
        bins: regular intervals per input (P1 §3.2: 4).
        ranges: ``{input: [low, high]}`` for the regular grid; P1's inputs have defaults
            (IR distances 0..1023, alpha -pi..pi).
        edges: ``{input: [low, b1, ..., high]}``: explicit interval boundaries instead.
        boxes: an explicit list of boxes instead of a grid, each ``[[m, M], ...]`` per input.
        areas: per choice, a table overriding any of ``inputs``, ``bins``, ``ranges``,
            ``edges``, ``boxes`` (P1 §2.1: each choice has its own area ``Z_ik``).
        priorities: ``{choice: positive integer}`` for every choice, the branching priorities
            (P1 §2.1); default: decreasing in the listed order (the first choice is preferred).
        lost: what a state whose every choice is losing picks, where P1 is silent:
            ``"priority"`` (P1 §2.5 step 2 read literally: all qualities are 0, so the
            maximal priority) or ``"delay"`` (the choice whose loss the dynamics can force
            latest, :meth:`PerceptiveGraph.loss_depths`, then the one blamed least often, then
            the one taken least often in that lost state, then priority). See the README,
            "Deviations and choices".
    """

    name: ClassVar[str] = "perceptive_graph"

    inputs: list[str] = attrs.field(factory=lambda: list(LOWER_AGENT_INPUTS), converter=_list)
    bins: int = DEFAULT_BINS
    ranges: dict[str, list[float]] = attrs.field(factory=dict)
    edges: dict[str, list[float]] = attrs.field(factory=dict)
    boxes: list[list[list[float]]] | None = None
    areas: dict[str, dict[str, Any]] = attrs.field(factory=dict)
    priorities: dict[str, int] = attrs.field(factory=dict)
    lost: str = attrs.field(default="priority")

    #: the agent's graph (built at :meth:`bind`)
    graph: PerceptiveGraph = attrs.field(init=False, default=None)
    #: failures blamed on this agent since :meth:`reset`
    failures: int = attrs.field(init=False, default=0)
    #: decisions taken (entries into a perceptive state) since :meth:`reset`
    decisions: int = attrs.field(init=False, default=0)
    _default: Area = attrs.field(init=False, default=None)
    _areas: list[Area] = attrs.field(init=False, factory=list)
    _area_of: list[int] = attrs.field(init=False, factory=list)
    _order: list[int] = attrs.field(init=False, factory=list)
    _b: int = attrs.field(init=False, default=-1)
    _key_now: int = attrs.field(init=False, default=-1)
    _option: str = attrs.field(init=False, default="")
    _delay: bool = attrs.field(init=False, default=False)

    def __attrs_post_init__(self) -> None:
        self._default = self._area({}, "learner")
        for choice, table in self.areas.items():
            if not isinstance(table, Mapping):
                raise ValueError(f"areas.{choice}: expected a table with some of "
                                 f"{', '.join(_AREA_KEYS)}")
            self._area(table, f"areas.{choice}")
        if self.lost not in LOST_RULES:
            raise ValueError(f"lost: {self.lost!r} is not a rule for a losing state; use one "
                             f"of {', '.join(map(repr, LOST_RULES))}")
        self._delay = self.lost == "delay"
        for choice, priority in self.priorities.items():
            if isinstance(priority, bool) or not isinstance(priority, int) or priority < 1:
                raise ValueError(f"priorities.{choice}: a branching priority is a positive "
                                 f"integer (P1 §2.1), got {priority!r}")

    def _area(self, table: Mapping[str, Any], where: str) -> Area:
        unknown = set(table) - set(_AREA_KEYS)
        if unknown:
            raise ValueError(f"{where}.{sorted(unknown)[0]}: unknown key; an area takes "
                             f"{', '.join(_AREA_KEYS)}")
        inputs = table.get("inputs", self.inputs)
        own = "inputs" in table
        return Area.from_params(
            inputs, bins=table.get("bins", self.bins),
            ranges=table.get("ranges", {} if own else self.ranges),
            edges=table.get("edges", {} if own else self.edges),
            boxes=table.get("boxes", None if own else self.boxes), where=where)

    # --- Learner protocol ---------------------------------------------------------------------

    def observes(self) -> tuple[str, ...]:
        """The inputs of every perceptual area (``key`` or ``key[i]``)."""
        keys = list(self.inputs)
        for table in self.areas.values():
            keys += list(table.get("inputs", ()))
        return tuple(dict.fromkeys(keys))

    def bind(self, options: Sequence[str]) -> None:
        super().bind(options)
        for table, label in ((self.areas, "areas"), (self.priorities, "priorities")):
            for choice in table:
                if choice not in self.options:
                    raise ValueError(f"{label}.{choice}: not one of the choices "
                                     f"({', '.join(self.options)})")
        shared: dict[Any, int] = {}
        self._areas, self._area_of = [], []
        for choice in self.options:
            area = (self._area(self.areas[choice], f"areas.{choice}") if choice in self.areas
                    else self._default)
            index = shared.setdefault(area.spec(), len(self._areas))
            if index == len(self._areas):
                self._areas.append(area)
            self._area_of.append(index)
        n = len(self.options)
        if self.priorities and set(self.priorities) != set(self.options):
            missing = [c for c in self.options if c not in self.priorities]
            raise ValueError(f"priorities: give a priority to every choice or to none; "
                             f"missing {', '.join(missing)}")
        priority = [self.priorities.get(c, n - k) for k, c in enumerate(self.options)]
        # P1 §2.5 step 2: maximal priority first; equal priorities keep the listed order
        self._order = sorted(range(n), key=lambda k: (-priority[k], k))
        self.graph = PerceptiveGraph(n)
        self._b = -1

    def reset(self, rng: np.random.Generator) -> None:
        """A new run: the graph starts empty (the learner draws no random numbers)."""
        self.graph = PerceptiveGraph(len(self.options))
        self.failures = 0
        self.decisions = 0
        self._b = -1

    def begin_trial(self, trial: int) -> None:
        self._b = -1

    def release(self) -> None:
        self._b = -1

    def choose(self, observation: Mapping[str, Any]) -> str:
        if len(self._areas) == 1:
            key = self._areas[0].box(observation)
        else:
            key = self._key(observation)
        b = self._b
        graph = self.graph
        if b >= 0:
            if key == self._key_now:  # step 3: execute while the state is unchanged
                self.last_criterion = "execute"
                return self._option
            p = graph.find(key)
            if p < 0:
                p = graph.node(key, self._state(observation))
            graph.add_arc(b, p)  # step 4: the arc N_B -> N_P', with back-propagation
        else:
            p = graph.find(key)
            if p < 0:
                p = graph.node(key, self._state(observation))  # step 1
        # step 2: maximal quality, ties by maximal branching priority
        n = graph.n_choices
        base = p * n
        quality = graph.b_quality
        order = self._order
        for k in order:
            if quality[base + k]:
                break
        else:
            k = order[0]
            if self._delay:  # every choice loses: the one that loses latest, blamed least,
                depth = graph.loss_depths()  # then taken least in this lost state
                failures = graph.b_failures
                tries = graph.b_tries
                best = (depth[base + k], -failures[base + k], -tries[base + k])
                for k2 in order:
                    rank = (depth[base + k2], -failures[base + k2], -tries[base + k2])
                    if rank > best:
                        k, best = k2, rank
                graph.try_lost(base + k)
        if not quality[base + k]:
            self.last_criterion = "lost"
        elif k == order[0]:
            self.last_criterion = "priority"
        else:
            self.last_criterion = "quality"
        self.last_values = (("quality", float(quality[base + k])), ("node", float(p)))
        self.decisions += 1
        self._b = base + k
        self._key_now = key
        self._option = self.options[k]
        return self._option

    def feedback(self, reward: float = 0.0, *, failure: bool = False) -> None:
        """A failure blamed on the current choice: arc ``N_B -> P_err`` (P1 §2.2, §1.2).

        Rewards are ignored: the constraint is binary (P1 §1.2).
        """
        if not failure:
            return
        self.failures += 1
        if self._b >= 0:
            self.graph.fail(self._b)
        self._b = -1  # the agent is in P_err; the next choice starts afresh

    # --- perception ---------------------------------------------------------------------------

    def _key(self, observation: Mapping[str, Any]) -> int:
        key = 0
        for area in self._areas:
            key = key * area.n_boxes + area.box(observation)
        return key

    def _state(self, observation: Mapping[str, Any]) -> tuple[int, ...]:
        boxes = [area.box(observation) for area in self._areas]
        return tuple(boxes[a] for a in self._area_of)

    def _key_of_state(self, state: Sequence[int]) -> int:
        first = {a: k for k, a in reversed(list(enumerate(self._area_of)))}
        key = 0
        for a, area in enumerate(self._areas):
            key = key * area.n_boxes + int(state[first[a]])
        return key

    def perceptive_state(self, observation: Mapping[str, Any]) -> tuple[int, ...]:
        """P1's perceptive state ``(j_1, ..., j_l)``: the box fired for each choice."""
        return self._state(observation)

    def state_key(self, observation: Mapping[str, Any]) -> int:
        """An integer naming the perceptive state of ``observation`` (equal iff same state)."""
        return self._key(observation)

    @property
    def current(self) -> tuple[int, str] | None:
        """``(N_P id, choice)`` being executed, or ``None`` (no choice, or just failed)."""
        if self._b < 0:
            return None
        return self._b // len(self.options), self._option

    def qualities(self, observation: Mapping[str, Any]) -> dict[str, int] | None:
        """The quality of each choice in the state of ``observation`` (``None``: never met)."""
        p = self.graph.find(self._key(observation))
        if p < 0:
            return None
        n = len(self.options)
        return {c: self.graph.b_quality[p * n + k] for k, c in enumerate(self.options)}

    def state_label(self, state: Sequence[int]) -> str:
        """``d_left 0 d_forward 2 d_right 1``: the interval index of each input of a state."""
        parts = []
        seen = set()
        for k, a in enumerate(self._area_of):
            if a in seen:
                continue
            seen.add(a)
            area = self._areas[a]
            if area.boxes:
                parts.append(f"box {state[k]}")
            else:
                parts += [f"{i} {j}" for i, j in zip(area.inputs, area.intervals(state[k]))]
        return " ".join(parts)

    # --- learned state ------------------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        return {
            "format": STATE_FORMAT,
            "options": list(self.options),
            "graph": self.graph.to_data(),
            "failures": self.failures,
            "decisions": self.decisions,
            "current": None if self._b < 0 else {"b": self._b, "key": self._key_now},
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        if state.get("format") != STATE_FORMAT:
            raise ValueError(f"state format {state.get('format')!r} is not {STATE_FORMAT!r}; "
                             f"this is not a perceptive_graph learner's state")
        options = list(state["options"])
        if options != list(self.options):
            raise ValueError(f"state options {options} differ from this learner's choices "
                             f"{list(self.options)}; load it into an agent with the same choices")
        data = state["graph"]
        keys = [self._key_of_state(s) for s in data["states"]]
        self.graph = PerceptiveGraph.from_data(data, keys)
        self.failures = int(state["failures"])
        self.decisions = int(state["decisions"])
        current = state.get("current")
        if current is None:
            self._b = -1
        else:
            self._b = int(current["b"])
            self._key_now = int(current["key"])
            self._option = self.options[self._b % len(self.options)]

    def summary(self) -> dict[str, int]:
        """Nodes (as P1 counts them), arcs, losing nodes, failures and decisions."""
        out = self.graph.summary()
        out["failures"] = self.failures
        out["decisions"] = self.decisions
        return out

    def to_dot(self, name: str = "agent") -> str:
        """The agent's graph in DOT, qualities shown (``+`` / ``-``)."""
        return self.graph.to_dot(name, self.options, self.state_label)

    def describe(self) -> str:
        s = self.summary()
        choices = ", ".join(self.options[k] for k in self._order) if self._order else "unbound"
        return (f"perceptive graph over ({', '.join(self.inputs)}), choices by priority: "
                f"{choices}; {s['perceptive_nodes']} perceptive states, {s['nodes']} nodes, "
                f"{s['arcs']} arcs ({s['failure_arcs']} to P_err); losing: "
                f"{s['losing_perceptive_nodes']} states, {s['losing_choice_nodes']} choices; "
                f"{s['failures']} failures blamed, {s['decisions']} decisions")

    # --- conformance --------------------------------------------------------------------------

    @classmethod
    def conformance_options(cls) -> tuple[str, ...]:
        return ("forward", "move_right", "turn_right")

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        """A random walk of P1's inputs, so that perceptive states change now and then."""
        values = np.array([100.0, 300.0, 100.0, 0.0])
        out = []
        for _ in range(60):
            values[:3] = np.clip(values[:3] + rng.normal(0, 120, 3), 0, 1023)
            values[3] = (values[3] + rng.normal(0, 0.5) + np.pi) % (2 * np.pi) - np.pi
            out.append({"d_left": float(values[0]), "d_forward": float(values[1]),
                        "d_right": float(values[2]), "alpha": float(values[3]),
                        "bump": bool(values[1] > 900)})
        return out
