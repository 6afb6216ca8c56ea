"""The perceptive graph of one agent and its consistency law (Davesne & Barret 1999, §2.2-2.4).

The graph has three kinds of node:

* ``N_P``, one per perceptive state the agent has met (a *maximising* node: the agent picks);
* ``N_B``, one per (``N_P``, choice) pair, created with its ``N_P`` (a *minimising* node: the
  dynamics of the world picks where the agent lands);
* ``P_err``, the single losing state (quality 0), reached when a failure is blamed on the agent.

Every node has a binary quality. The consistency law (P1 eqs. 1 and 2) is minimax:
``q(N_P) = max q(N_B children)`` and ``q(N_B) = min q(N_P' children)``; a node with no child is
optimistic (``q = 1``). Arcs ``N_B -> N_P'`` are only ever *added*, so qualities only ever go
from 1 to 0 — which makes P1's back-propagation (§2.4) exactly the backward *attractor*
computation of a reachability game, done incrementally with one counter per ``N_P`` (the
number of its choices still winning):

* an ``N_B`` becomes losing as soon as one successor is losing (the dynamics can force it);
* an ``N_P`` becomes losing when its counter reaches 0 (every choice is losing).

Each node changes at most once over the whole life of the graph, and a change visits only the
node's parent (for an ``N_B``) or the ``N_B`` nodes with an arc into it (for an ``N_P``). So
an update costs O(nodes it changes + arcs into them), never O(graph). :attr:`visits` counts
that work, so tests can show it.

Rejected: recomputing every quality by fixed-point iteration after each new arc (simple, but
O(graph) per step, which is what the issue rules out). :meth:`PerceptiveGraph.recompute` is
the same attractor computed from scratch, used when a saved graph is loaded.

Node ids: ``N_P`` ids count from 0 in creation order; the ``N_B`` of choice ``k`` of ``N_P``
``p`` has id ``p * n_choices + k``; :data:`P_ERR` is ``-1`` in successor lists.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

__all__ = ["PerceptiveGraph", "P_ERR"]

#: the id of the losing state P_err in successor lists (P1 §2.2)
P_ERR = -1
#: quality of P_err (P1 §2.3: "the losing state P_err, which quality is 0")
Q_PERR = 0
#: quality of a node without children yet: optimistic (P1 §2.4, the law holds vacuously)
Q_UNKNOWN = 1


class PerceptiveGraph:
    """One agent's perceptive graph with incremental minimax qualities.

    Args:
        n_choices: the number of choices of the agent (``l`` in P1).

    Attributes:
        states: per ``N_P`` id, its perceptive state (the tuple of box indices).
        p_quality: per ``N_P`` id, its quality (0 or 1).
        b_quality: per ``N_B`` id, its quality (0 or 1).
        b_successors: per ``N_B`` id, the ``N_P`` ids (or :data:`P_ERR`) it has arcs to, in
            the order they were experienced.
        b_failures: per ``N_B`` id, the failures blamed on it (:meth:`fail`); the arc to
            ``P_err`` exists once, this counts every time.
        b_tries: per ``N_B`` id, the times its choice was taken while its ``N_P`` was losing
            (:meth:`try_lost`: the learner's ``lost="delay"`` rule takes turns between
            choices that are otherwise equally bad).
        visits: nodes visited by back-propagation since the graph was created (work counter).
        changed: nodes whose quality back-propagation changed, since the graph was created.
    """

    def __init__(self, n_choices: int) -> None:
        if n_choices < 1:
            raise ValueError(f"n_choices: an agent needs at least one choice, got {n_choices}")
        self.n_choices = n_choices
        self.states: list[tuple[int, ...]] = []
        self.p_quality: list[int] = []
        self.b_quality: list[int] = []
        self.b_successors: list[list[int]] = []
        self.b_failures: list[int] = []
        self.b_tries: list[int] = []
        self._index: dict[Any, int] = {}
        self._alive: list[int] = []  # per N_P: number of its N_B still winning
        self._predecessors: list[list[int]] = []  # per N_P: N_B ids with an arc into it
        self._arcs: set[int] = set()  # b * stride + (p + 1)
        self._stride = 1 << 32
        self.arc_count = 0
        self.visits = 0
        self.changed = 0
        self._depth: list[int] | None = None  # per N_B: loss depth (see loss_depths)

    # --- structure ----------------------------------------------------------------------------

    def __len__(self) -> int:
        """Number of nodes: every ``N_P``, every ``N_B`` and ``P_err`` (P1 §3.3 counts so)."""
        return len(self.states) * (1 + self.n_choices) + 1

    def find(self, key: Any) -> int:
        """The ``N_P`` id of the perceptive state with lookup ``key``, or -1."""
        return self._index.get(key, -1)

    def node(self, key: Any, state: tuple[int, ...]) -> int:
        """The ``N_P`` id of ``key``, created with its ``N_B`` children if new (P1 §2.5 step 1)."""
        p = self._index.get(key)
        if p is None:
            p = len(self.states)
            self._index[key] = p
            self.states.append(state)
            self.p_quality.append(Q_UNKNOWN)
            self._alive.append(self.n_choices)
            self._predecessors.append([])
            for _ in range(self.n_choices):
                self.b_quality.append(Q_UNKNOWN)
                self.b_successors.append([])
                self.b_failures.append(0)
                self.b_tries.append(0)
        return p

    def has_arc(self, b: int, p: int) -> bool:
        return b * self._stride + p + 1 in self._arcs

    def add_arc(self, b: int, p: int) -> bool:
        """Add the experienced transition ``N_B b -> N_P p`` (or P_err) and restore the law.

        Returns whether the arc was new (P1 §2.5 step 4: an arc is created once).
        """
        code = b * self._stride + p + 1
        if code in self._arcs:
            return False
        if not 0 <= b < len(self.b_quality):
            raise IndexError(f"N_B {b} does not exist ({len(self.b_quality)} N_B nodes)")
        if p != P_ERR and not 0 <= p < len(self.states):
            raise IndexError(f"N_P {p} does not exist ({len(self.states)} N_P nodes)")
        self._arcs.add(code)
        self.arc_count += 1
        self._depth = None
        self.b_successors[b].append(p)
        if p != P_ERR:
            self._predecessors[p].append(b)
        losing = p == P_ERR or self.p_quality[p] == 0
        if losing and self.b_quality[b]:
            self._lose(b)
        return True

    def fail(self, b: int) -> bool:
        """A failure blamed on ``N_B b``: the arc to ``P_err`` (if new) and its count."""
        self.b_failures[b] += 1
        return self.add_arc(b, P_ERR)

    def try_lost(self, b: int) -> None:
        """``N_B b`` is taken although its ``N_P`` is losing: count it (:attr:`b_tries`)."""
        self.b_tries[b] += 1

    def _lose(self, b: int) -> None:
        """``N_B b`` just became losing: back-propagate (the attractor grows backwards)."""
        b_quality = self.b_quality
        p_quality = self.p_quality
        alive = self._alive
        preds = self._predecessors
        n = self.n_choices
        b_quality[b] = 0
        stack = [b]
        visits = changed = 0
        while stack:
            b = stack.pop()
            changed += 1
            p = b // n
            visits += 1
            alive[p] -= 1
            if alive[p] == 0:  # eq. (1): every choice of N_P is losing
                p_quality[p] = 0
                changed += 1
                for b2 in preds[p]:
                    visits += 1
                    if b_quality[b2]:  # eq. (2): one losing child makes N_B losing
                        b_quality[b2] = 0
                        stack.append(b2)
        self.visits += visits
        self.changed += changed

    def loss_depths(self) -> list[int]:
        """Per ``N_B``: in how many decisions the dynamics can force ``P_err`` (0: winning).

        The attractor's rank: an ``N_B`` with an arc to ``P_err`` has depth 1; otherwise
        ``1 + min`` over its losing successors ``N_P'`` of ``depth(N_P')``, where an ``N_P``'s
        depth is the ``max`` of its choices' (the agent delays, the dynamics hurries - the
        minimax of P1 §2.3 with the length of the game as the stake). Computed by a
        breadth-first search backwards from ``P_err`` over the losing nodes, O(losing nodes +
        arcs into them), and cached until the next new arc.
        """
        depth = self._depth
        if depth is not None:
            return depth
        n = self.n_choices
        b_quality = self.b_quality
        preds = self._predecessors
        depth = [0] * len(b_quality)
        left = [n] * len(self.states)
        queue = [b for b, successors in enumerate(self.b_successors) if P_ERR in successors]
        for b in queue:
            depth[b] = 1
        for b in queue:  # the list grows while it is read: a FIFO queue
            p = b // n
            left[p] -= 1
            if left[p] == 0:  # every choice of N_P loses; the last one found is the deepest
                d = depth[b] + 1
                for b2 in preds[p]:
                    if not depth[b2] and not b_quality[b2]:
                        depth[b2] = d
                        queue.append(b2)
        self._depth = depth
        return depth

    # --- whole-graph views --------------------------------------------------------------------

    def recompute(self) -> None:
        """Recompute every quality from the arcs alone (the attractor from scratch)."""
        n = self.n_choices
        self._depth = None
        self.p_quality = [Q_UNKNOWN] * len(self.states)
        self.b_quality = [Q_UNKNOWN] * len(self.b_successors)
        self._alive = [n] * len(self.states)
        for b, successors in enumerate(self.b_successors):
            if P_ERR in successors and self.b_quality[b]:
                self._lose(b)

    def consistency_errors(self) -> list[str]:
        """Nodes breaking the consistency law (empty when the law holds everywhere)."""
        errors = []
        n = self.n_choices
        for b, successors in enumerate(self.b_successors):
            want = min((Q_PERR if s == P_ERR else self.p_quality[s] for s in successors),
                       default=Q_UNKNOWN)
            if self.b_quality[b] != want:
                errors.append(f"N_B {b}: q = {self.b_quality[b]}, min of children = {want}")
        for p in range(len(self.states)):
            want = max(self.b_quality[p * n:(p + 1) * n])
            if self.p_quality[p] != want:
                errors.append(f"N_P {p}: q = {self.p_quality[p]}, max of children = {want}")
        return errors

    def summary(self) -> dict[str, int]:
        """Counts: nodes (as P1 counts them), arcs, losing nodes."""
        return {
            "perceptive_nodes": len(self.states),
            "choice_nodes": len(self.b_quality),
            "nodes": len(self),
            "arcs": self.arc_count,
            "failure_arcs": sum(1 for s in self.b_successors for p in s if p == P_ERR),
            "losing_perceptive_nodes": self.p_quality.count(0),
            "losing_choice_nodes": self.b_quality.count(0),
        }

    # --- plain data ---------------------------------------------------------------------------

    def to_data(self) -> dict[str, Any]:
        """The graph as plain data (qualities are kept so that loading can check them)."""
        return {
            "n_choices": self.n_choices,
            "states": [list(s) for s in self.states],
            "successors": [list(s) for s in self.b_successors],
            "p_quality": list(self.p_quality),
            "b_quality": list(self.b_quality),
            "visits": self.visits,
            "changed": self.changed,
            "failures": list(self.b_failures),
            "tries": list(self.b_tries),
        }

    @classmethod
    def from_data(cls, data: Mapping[str, Any], keys: Iterable[Any] | None = None
                  ) -> PerceptiveGraph:
        """Rebuild from :meth:`to_data`; qualities are recomputed and must match the saved ones.

        Args:
            data: what :meth:`to_data` returned.
            keys: the lookup key of each state in order (default: the state tuple itself).
        """
        graph = cls(int(data["n_choices"]))
        states = [tuple(int(j) for j in s) for s in data["states"]]
        keys = list(states if keys is None else keys)
        for key, state in zip(keys, states, strict=True):
            if graph.node(key, state) != len(graph.states) - 1:
                raise ValueError(f"states: perceptive state {state} appears twice")
        successors = data["successors"]
        if len(successors) != len(graph.b_successors):
            raise ValueError(f"successors: expected {len(graph.b_successors)} lists "
                             f"(one per N_B), got {len(successors)}")
        for b, targets in enumerate(successors):
            for p in targets:
                p = int(p)
                if p != P_ERR and not 0 <= p < len(states):
                    raise ValueError(f"successors[{b}]: N_P {p} does not exist")
                code = b * graph._stride + p + 1
                if code in graph._arcs:
                    raise ValueError(f"successors[{b}]: arc to {p} appears twice")
                graph._arcs.add(code)
                graph.arc_count += 1
                graph.b_successors[b].append(p)
                if p != P_ERR:
                    graph._predecessors[p].append(b)
        graph.recompute()
        if (list(data["p_quality"]) != graph.p_quality
                or list(data["b_quality"]) != graph.b_quality):
            raise ValueError("qualities: the saved qualities break the consistency law for the "
                             "saved arcs; the state was edited or corrupted")
        graph.visits = int(data.get("visits", 0))
        graph.changed = int(data.get("changed", 0))
        failures = data.get("failures")
        if failures is not None:
            if len(failures) != len(graph.b_failures):
                raise ValueError(f"failures: expected {len(graph.b_failures)} counts (one per "
                                 f"N_B), got {len(failures)}")
            graph.b_failures = [int(f) for f in failures]
        tries = data.get("tries")  # absent from states saved before the count existed
        if tries is not None:
            if len(tries) != len(graph.b_tries):
                raise ValueError(f"tries: expected {len(graph.b_tries)} counts (one per N_B), "
                                 f"got {len(tries)}")
            graph.b_tries = [int(t) for t in tries]
        return graph

    # --- export -------------------------------------------------------------------------------

    def to_dot(self, name: str = "agent", choices: Sequence[str] | None = None,
               state_label: Any = None) -> str:
        """The graph in Graphviz DOT: N_P ellipses, N_B boxes, P_err; + / - qualities.

        Args:
            name: the graph's name (the agent).
            choices: choice names for the N_B labels (default ``C1..Cl``).
            state_label: ``f(state) -> str`` for the N_P labels (default: the tuple).
        """
        n = self.n_choices
        choices = list(choices) if choices is not None else [f"C{k + 1}" for k in range(n)]
        label = state_label or (lambda s: "(" + ", ".join(map(str, s)) + ")")

        def sign(q: int) -> str:
            return "+" if q else "-"

        def colour(q: int) -> str:
            return "#2e7d32" if q else "#c62828"

        lines = [f'digraph "{_escape(name)}" {{', "  rankdir=LR;",
                 '  node [fontname="Helvetica", fontsize=10];',
                 '  perr [label="P_err\\nq=-", shape=doubleoctagon, color="#c62828"];']
        for p, state in enumerate(self.states):
            q = self.p_quality[p]
            lines.append(f'  p{p} [label="{_escape(label(state))}\\nq={sign(q)}", '
                         f'shape=ellipse, color="{colour(q)}"];')
            for k in range(n):
                b = p * n + k
                qb = self.b_quality[b]
                lines.append(f'  b{b} [label="{_escape(choices[k])}\\nq={sign(qb)}", '
                             f'shape=box, color="{colour(qb)}"];')
                lines.append(f"  p{p} -> b{b} [style=dotted, arrowhead=none];")
        for b, successors in enumerate(self.b_successors):
            for s in successors:
                target = "perr" if s == P_ERR else f"p{s}"
                lines.append(f"  b{b} -> {target};")
        lines.append("}")
        return "\n".join(lines) + "\n"


def _escape(text: str) -> str:
    return str(text).replace("\\", "\\\\").replace('"', '\\"')
