"""The history tree of one task (Michaud & Mataric 1998, §2.1, §2.3, §2.4).

A tree stores the sequences of behavior use of past trials of a task. A node holds the
symbol of the behavior in use and ``n``, the number of stored trials whose path went through
it; consecutive cycles with the same symbol are one node. Each path ends in an *end node*
``E`` that holds the performance of the path (averaged over its last 10 reuses) and the trial
number of its last use, which decides which path is forgotten first.

The invariant ``n(node) = sum of n(children)`` (every stored trial ends in exactly one end
node) holds for every node but the ones of a path still being built, whose ``n`` is 0 until
the trial ends (:meth:`HistoryTree.complete`). Relations 2 and 3 ignore such nodes.

Each node caches ``mass`` = sum of eval(T)_j * n_j over the end nodes below it, so that
Relations 2 and 3 at a node cost one pass over its children rather than a walk of its subtree
(a decision at the first junction of a 1,000-node tree: ~150 us walked, ~3 us cached). A
node's mass is always recomputed *from its children's masses*, in child order, along the path
that changed — never adjusted by a difference — so it is a deterministic function of the
tree's contents: a tree rebuilt from plain data recomputes bit-identical masses.

The list notation of Fig. 1 is the text form: a segment is ``(`` nodes ``)``, a junction's
branches are segments nested after the last node of the segment they leave::

    ((S 5) (A 5) ((S 3) (A 3) (S 3) (E 3 60)) ((F 2) (A 2) ((S 1) (E 1 80)) ((T 1) (S 1) (E 1 70))))

An end node may carry its trial number as a fourth item, ``(E 3 60 @12)``; the paper's
figures omit it.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any, NamedTuple

from ethogram.errors import UserError

__all__ = [
    "END",
    "PERFORMANCE_MEMORY",
    "Node",
    "HistoryTree",
    "Expectations",
    "ListNotationError",
    "format_number",
]

#: Symbol of end nodes (§2.1).
END = "E"
#: An end node's performance is the average over the last 10 uses of its path
#: (Michaud & Mataric 1998, §2.1: "the last 10 trials ... determined empirically").
PERFORMANCE_MEMORY = 10


class ListNotationError(UserError, ValueError):
    """Text that is not a tree in the list notation of Fig. 1."""

    def __init__(self, text: str, position: int, problem: str) -> None:
        excerpt = text[max(0, position - 20): position + 20]
        super().__init__(
            f"list notation, character {position}: {problem} (near {excerpt!r}); write a tree "
            f"as in Michaud & Mataric 1998, Fig. 1: ((S 5) (A 5) ((S 3) (E 3 60)) ((F 2) ...))")
        self.position = position
        self.problem = problem


class Node:
    """One node of a history tree: a symbol and a count; end nodes also a performance."""

    __slots__ = ("symbol", "n", "children", "parent", "history", "performance", "trial", "mass")

    def __init__(self, symbol: str, parent: Node | None = None) -> None:
        #: the behavior's symbol (a task letter, ``A``, ``F``...), or ``E`` for an end node
        self.symbol = symbol
        #: stored trials whose path goes through this node
        self.n = 0
        #: children by symbol, in the order they were first created
        self.children: dict[str, Node] = {}
        self.parent = parent
        #: end nodes: the performances of the last uses of the path, oldest first
        self.history: list[float] = []
        #: end nodes: the mean of ``history`` (eval(T) of the path, in %)
        self.performance = 0.0
        #: end nodes: the trial number of the path's last use (``None`` if unknown)
        self.trial: int | None = None
        #: sum of eval(T)_j * n_j over the end nodes j below (the numerator of Relation 2)
        self.mass = 0.0

    @property
    def is_end(self) -> bool:
        return self.symbol == END

    def counted_children(self) -> list[Node]:
        """Children of stored paths (``n > 0``), in creation order."""
        return [c for c in self.children.values() if c.n > 0]

    def path(self) -> str:
        """The symbols from the root down to this node."""
        symbols = []
        node: Node | None = self
        while node is not None:
            symbols.append(node.symbol)
            node = node.parent
        return "".join(reversed(symbols))

    def record(self, performance: float, memory: int = PERFORMANCE_MEMORY) -> None:
        """End nodes: remember one more use of the path with ``performance`` (§2.1)."""
        self.history.append(float(performance))
        if len(self.history) > memory:
            del self.history[: len(self.history) - memory]
        self.performance = sum(self.history) / len(self.history)

    def __repr__(self) -> str:
        if self.is_end:
            return f"Node(E, n={self.n}, performance={self.performance:g}, trial={self.trial})"
        return f"Node({self.symbol}, n={self.n}, children={list(self.children)})"


class Expectations(NamedTuple):
    """Relations 2 and 3 at one position of a tree."""

    #: E(eval), in % (0 when nothing is stored below the position: a new path)
    total: float
    #: E_i(eval) per sub-path, keyed by the symbol of the sub-path's first node
    by_symbol: dict[str, float]
    #: n_i per sub-path
    counts: dict[str, int]


def subtree_mass(node: Node) -> float:
    """Sum over the end nodes j below ``node`` of eval(T)_j * n_j (the numerator of Rel. 2)."""
    return node.mass


def _own_mass(node: Node) -> float:
    if node.is_end:
        return node.performance * node.n
    total = 0.0
    for child in node.children.values():
        if child.n > 0:
            total += child.mass
    return total


def refresh(node: Node | None) -> None:
    """Recompute ``mass`` from ``node`` up to the root (after a change below ``node``)."""
    while node is not None:
        node.mass = _own_mass(node)
        node = node.parent


def refresh_all(root: Node | None) -> None:
    """Recompute every ``mass``, children before parents."""
    if root is None:
        return
    order = []
    stack = [root]
    while stack:
        node = stack.pop()
        order.append(node)
        stack.extend(node.children.values())
    for node in reversed(order):
        node.mass = _own_mass(node)


def format_number(value: float) -> str:
    """``60.0 -> "60"``, other floats in their shortest round-tripping form."""
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return repr(float(value))


class HistoryTree:
    """The tree of one task.

    Args:
        task: the task's symbol (the root node's symbol), e.g. ``"S"``.
    """

    def __init__(self, task: str) -> None:
        self.task = task
        self.root: Node | None = None
        #: end nodes of stored paths, in the order they were created
        self._ends: list[Node] = []
        self._size = 0

    # --- building -----------------------------------------------------------------------------

    def start(self) -> Node:
        """The root, created if the tree is empty: where every trial of the task begins."""
        if self.root is None:
            self.root = Node(self.task)
            self._size = 1
        return self.root

    def step(self, node: Node, symbol: str) -> tuple[Node, bool]:
        """The child of ``node`` for ``symbol`` (created if new) and whether it was created."""
        child = node.children.get(symbol)
        if child is not None:
            return child, False
        child = node.children[symbol] = Node(symbol, node)
        self._size += 1
        return child, True

    def complete(self, last: Node, performance: float, trial: int | None,
                 memory: int = PERFORMANCE_MEMORY) -> tuple[Node, bool]:
        """End the path at ``last``: store ``performance`` in its end node, count the trial.

        Returns the end node and whether the path was new (a completely reused path averages
        the stored and current performances over the last ``memory`` uses, §2.1).
        """
        end, created = self.step(last, END)
        if created:
            self._ends.append(end)
        end.record(performance, memory)
        end.trial = trial
        node: Node | None = end
        while node is not None:
            node.n += 1
            node = node.parent
        refresh(end)
        return end, created

    def delete_oldest(self) -> int:
        """Forget the path whose end node has the oldest trial number (§2.4).

        The counts along the path are decreased by the path's count and the nodes left with
        no stored trial are removed. Returns the number of nodes removed.
        """
        if not self._ends:
            return 0
        oldest = min(self._ends, key=_age)
        self._ends.remove(oldest)
        k = oldest.n
        removed = 0
        survivor: Node | None = None
        node: Node | None = oldest
        while node is not None:
            parent = node.parent
            node.n -= k
            if survivor is None and node.n <= 0 and not any(
                    c.n > 0 for c in node.children.values()):
                removed += _size(node)
                if parent is None:
                    self.root = None
                else:
                    del parent.children[node.symbol]
            elif survivor is None:
                survivor = node
            node = parent
        refresh(survivor)
        self._size -= removed
        return removed

    def forget(self, threshold: int) -> int:
        """Delete oldest paths while more than ``threshold`` are stored; nodes removed."""
        removed = 0
        while len(self._ends) > threshold:
            removed += self.delete_oldest()
        return removed

    # --- reading ------------------------------------------------------------------------------

    @property
    def paths(self) -> int:
        """Number of different paths stored (end nodes)."""
        return len(self._ends)

    def ends(self) -> list[Node]:
        """The end nodes, oldest created first."""
        return list(self._ends)

    def nodes(self) -> Iterator[Node]:
        """Every node, depth first, children in creation order."""
        if self.root is None:
            return
        stack = [self.root]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.children.values()))

    def node_count(self) -> int:
        """Number of nodes, end nodes included (the quantity of Figs. 10, 12 and 16)."""
        return self._size

    def find(self, path: str | Sequence[str]) -> Node:
        """The node reached by ``path``: symbols from the root, e.g. ``"SA"`` or ``["S", "A"]``."""
        symbols = list(path)
        if self.root is None:
            raise KeyError(f"path {''.join(symbols)!r}: the {self.task} tree is empty")
        if not symbols or symbols[0] != self.root.symbol:
            raise KeyError(f"path {''.join(symbols)!r} must start with the root symbol "
                           f"{self.root.symbol!r}")
        node = self.root
        for depth, symbol in enumerate(symbols[1:], start=1):
            child = node.children.get(symbol)
            if child is None:
                raise KeyError(f"path {''.join(symbols)!r}: no {symbol!r} after "
                               f"{''.join(symbols[:depth])!r} (children there: "
                               f"{', '.join(node.children) or 'none'})")
            node = child
        return node

    def expectations(self, path: str | Sequence[str] | Node) -> Expectations:
        """E(eval) at the node reached by ``path`` and E_i(eval) per sub-path (Rels. 2, 3).

        ``E_i = sum_j eval(T)_j * n_j / n_i`` over the end nodes j reachable through sub-path i;
        ``E = sum_i E_i * n_i / n``. A position with nothing stored below has ``E = 0``.
        """
        node = path if isinstance(path, Node) else self.find(path)
        return expectations_at(node)

    # --- list notation ------------------------------------------------------------------------

    def to_list_notation(self, *, trials: bool = True, digits: int | None = None) -> str:
        """The tree in the list notation of Fig. 1.

        Args:
            trials: write end nodes' trial numbers (``@12``) when known.
            digits: round performances to this many decimals (``None``: exact, so that
                :meth:`from_list_notation` gives the same tree back).
        """
        if self.root is None:
            return "()"
        out: list[str] = []
        _format_segment(self.root, out, trials, digits)
        return "".join(out)

    @classmethod
    def from_list_notation(cls, text: str) -> HistoryTree:
        """Parse the list notation of Fig. 1; counts must add up (``n = sum of children``)."""
        tokens = list(_tokens(text))
        parser = _Parser(text, tokens)
        tree = parser.parse()
        return tree

    # --- plain data ---------------------------------------------------------------------------

    def to_data(self) -> list[list[Any]]:
        """Flat plain data: one row per node in depth-first order, parents before children.

        Rows: ``[parent_index, symbol, n]`` and, for end nodes,
        ``[parent_index, "E", n, history, trial]``. A flat list survives any JSON depth limit.
        """
        rows: list[list[Any]] = []
        index: dict[int, int] = {}
        for node in self.nodes():
            parent = -1 if node.parent is None else index[id(node.parent)]
            index[id(node)] = len(rows)
            if node.is_end:
                rows.append([parent, END, node.n, list(node.history), node.trial])
            else:
                rows.append([parent, node.symbol, node.n])
        return rows

    @classmethod
    def from_data(cls, task: str, rows: Iterable[Sequence[Any]],
                  ends: Sequence[int] | None = None) -> tuple[HistoryTree, list[Node]]:
        """Rebuild a tree from :meth:`to_data`; returns it and its nodes in row order.

        ``ends`` (row indices) restores the order in which end nodes were created.
        """
        tree = cls(task)
        made: list[Node] = []
        for i, row in enumerate(rows):
            parent_index, symbol, n = int(row[0]), str(row[1]), int(row[2])
            parent = None if parent_index < 0 else made[parent_index]
            if parent is None:
                if tree.root is not None:
                    raise ValueError(f"tree {task}: row {i} is a second root")
                node = tree.root = Node(symbol)
            else:
                node = parent.children[symbol] = Node(symbol, parent)
            node.n = n
            if symbol == END:
                node.history = [float(v) for v in row[3]]
                node.performance = (sum(node.history) / len(node.history)
                                    if node.history else 0.0)
                node.trial = None if row[4] is None else int(row[4])
            made.append(node)
        if ends is None:
            tree._ends = [node for node in made if node.is_end]
        else:
            tree._ends = [made[i] for i in ends]
        tree._size = len(made)
        refresh_all(tree.root)
        return tree, made

    def to_segments(self) -> dict[str, list[Any]]:
        """Compact plain data: the tree as its segments, without a row per node.

        A segment is a chain of nodes each with a single child but the last (the list
        notation's segment): ``[parent_segment, symbols, n]`` — the index of the segment whose
        last node is the parent (-1 for the root's), the chain's symbols as one string
        (``"SASAT"``; a list when a symbol is longer than one letter) and the chain's count,
        one integer when every node of the chain has the same ``n`` (always, between trials:
        ``n = sum of children``) or one per node. Segments come in depth-first order, children
        in creation order, so node ``i`` of the concatenated chains is node ``i`` of
        :meth:`nodes`. ``ends`` holds, per end node in creation order, ``[segment, history,
        trial]``. A P2 tree is mostly long chains (a trial's path of ~30 nodes branches at a
        few junctions), so this is a fifth of :meth:`to_data`'s size, and it is rewritten into
        ``resume.json`` after every trial.
        """
        segments: list[list[Any]] = []
        end_segment: dict[int, int] = {}
        stack: list[tuple[Node, int]] = [] if self.root is None else [(self.root, -1)]
        while stack:
            node, parent = stack.pop()
            symbols = [node.symbol]
            counts = [node.n]
            while len(node.children) == 1:
                node = next(iter(node.children.values()))
                symbols.append(node.symbol)
                counts.append(node.n)
            index = len(segments)
            if node.is_end:
                end_segment[id(node)] = index
            packed = "".join(symbols) if all(len(s) == 1 for s in symbols) else symbols
            segments.append([parent, packed,
                             counts[0] if counts.count(counts[0]) == len(counts) else counts])
            stack.extend((child, index) for child in reversed(node.children.values()))
        ends = [[end_segment[id(e)], list(e.history), e.trial] for e in self._ends]
        return {"segments": segments, "ends": ends}

    @classmethod
    def from_segments(cls, task: str,
                      data: Mapping[str, Sequence[Any]]) -> tuple[HistoryTree, list[Node]]:
        """Rebuild a tree from :meth:`to_segments`; returns it and its nodes in order.

        Raises:
            ValueError: the data is not a tree (a second root, a parent that comes later or is
                an end node, two sub-paths with one symbol, an end node without its entry).
        """
        tree = cls(task)
        made: list[Node] = []
        last: list[Node] = []
        for i, (parent_index, packed, count) in enumerate(data["segments"]):
            symbols = list(packed) if isinstance(packed, str) else [str(s) for s in packed]
            counts = [int(count)] * len(symbols) if isinstance(count, int) else [
                int(c) for c in count]
            if not symbols or len(counts) != len(symbols):
                raise ValueError(f"tree {task}: segment {i} has {len(symbols)} symbols and "
                                 f"{len(counts)} counts")
            parent_index = int(parent_index)
            if parent_index >= i or (parent_index < 0 and tree.root is not None):
                raise ValueError(f"tree {task}: segment {i} has parent {parent_index}, not an "
                                 f"earlier segment (or is a second root)")
            parent = None if parent_index < 0 else last[parent_index]
            for symbol, n in zip(symbols, counts):
                if parent is None:
                    node = tree.root = Node(symbol)
                elif parent.is_end or symbol in parent.children:
                    raise ValueError(f"tree {task}: segment {i}: {symbol!r} cannot follow "
                                     f"{parent.path()!r}")
                else:
                    node = parent.children[symbol] = Node(symbol, parent)
                node.n = n
                made.append(node)
                parent = node
            last.append(node)
        for segment, history, trial in data["ends"]:
            end = last[int(segment)]
            if not end.is_end or end.trial is not None or end.history:
                raise ValueError(f"tree {task}: end entry for segment {segment}, which does not "
                                 f"end in a (single) end node")
            end.history = [float(v) for v in history]
            if not end.history:
                raise ValueError(f"tree {task}: the end node of segment {segment} has no "
                                 f"performance")
            end.performance = sum(end.history) / len(end.history)
            end.trial = None if trial is None else int(trial)
            tree._ends.append(end)
        if len(tree._ends) != sum(1 for node in made if node.is_end):
            raise ValueError(f"tree {task}: {len(tree._ends)} end entries for "
                             f"{sum(1 for node in made if node.is_end)} end nodes")
        tree._size = len(made)
        refresh_all(tree.root)
        return tree, made

    def end_order(self, rows_index: dict[int, int]) -> list[int]:
        """Row indices of the end nodes in creation order (for :meth:`from_data`)."""
        return [rows_index[id(e)] for e in self._ends]

    def row_index(self) -> dict[int, int]:
        """``id(node) -> row`` in the order of :meth:`to_data`."""
        return {id(node): i for i, node in enumerate(self.nodes())}

    def __repr__(self) -> str:
        return f"HistoryTree({self.task!r}, nodes={self.node_count()}, paths={self.paths})"


def expectations_at(node: Node) -> Expectations:
    """Relations 2 and 3 at ``node`` (see :meth:`HistoryTree.expectations`)."""
    by_symbol: dict[str, float] = {}
    counts: dict[str, int] = {}
    total_mass = 0.0
    total_n = 0
    for child in node.children.values():
        if child.n <= 0:
            continue
        mass = subtree_mass(child)
        by_symbol[child.symbol] = mass / child.n
        counts[child.symbol] = child.n
        total_mass += mass
        total_n += child.n
    total = total_mass / total_n if total_n else 0.0
    return Expectations(total, by_symbol, counts)


def _age(end: Node) -> int:
    # ties (unknown trials) go to the path created first: min() keeps the first of equals
    return -1 if end.trial is None else end.trial


def _size(node: Node) -> int:
    count = 0
    stack = [node]
    while stack:
        current = stack.pop()
        count += 1
        stack.extend(current.children.values())
    return count


def _format_node(node: Node, out: list[str], trials: bool, digits: int | None) -> None:
    if node.is_end:
        value = node.performance if digits is None else round(node.performance, digits)
        out.append(f"(E {node.n} {format_number(value)}")
        if trials and node.trial is not None:
            out.append(f" @{node.trial}")
        out.append(")")
    else:
        out.append(f"({node.symbol} {node.n})")


def _format_segment(first: Node, out: list[str], trials: bool, digits: int | None) -> None:
    # iterative: a long trial makes a deep path, and paths nest only at junctions
    stack: list[Node | None] = [first]
    while stack:
        item = stack.pop()
        if item is None:
            out.append(")")
            continue
        if out and out[-1] != "(":
            out.append(" ")
        out.append("(")
        node = item
        _format_node(node, out, trials, digits)
        while len(node.children) == 1:
            node = next(iter(node.children.values()))
            out.append(" ")
            _format_node(node, out, trials, digits)
        stack.append(None)
        stack.extend(reversed(list(node.children.values())))


_TOKEN = re.compile(r"\s*(?:(\()|(\))|(@?[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)|([A-Za-z]))")


def _tokens(text: str) -> Iterator[tuple[str, str, int]]:
    """``(kind, value, position)`` with kind one of ``( ) num sym``."""
    pos = 0
    while pos < len(text):
        if text[pos:].strip() == "":
            return
        match = _TOKEN.match(text, pos)
        if match is None:
            start = pos + len(text[pos:]) - len(text[pos:].lstrip())
            raise ListNotationError(text, start, f"unexpected character {text[start]!r}")
        kinds = ("(", ")", "num", "sym")
        for group, kind in enumerate(kinds, start=1):
            if match.group(group) is not None:
                yield kind, match.group(group), match.start(group)
                break
        pos = match.end()


class _Parser:
    def __init__(self, text: str, tokens: list[tuple[str, str, int]]) -> None:
        self.text = text
        self.tokens = tokens
        self.i = 0

    def peek(self, offset: int = 0) -> tuple[str, str, int]:
        j = self.i + offset
        if j < len(self.tokens):
            return self.tokens[j]
        return ("end", "", len(self.text))

    def expect(self, kind: str, what: str) -> tuple[str, str, int]:
        token = self.peek()
        if token[0] != kind:
            found = "the end of the text" if token[0] == "end" else repr(token[1])
            raise ListNotationError(self.text, token[2], f"expected {what}, found {found}")
        self.i += 1
        return token

    def parse(self) -> HistoryTree:
        if self.peek()[0] == "(" and self.peek(1)[0] == ")" and self.peek(2)[0] == "end":
            return HistoryTree("S")
        self.expect("(", "'(' opening the tree")
        if self.peek()[0] != "(" or self.peek(1)[0] != "sym":
            raise ListNotationError(self.text, self.peek()[2], "a tree starts with its root "
                                    "node, e.g. (S 5)")
        symbol = self.peek(1)[1]
        tree = HistoryTree(symbol)
        self.i -= 1  # re-read the tree's opening parenthesis as the first segment's
        ends: list[Node] = []
        root = self.segment(None, ends)
        tree.root = root
        tree._ends = ends
        tree._size = _size(root)
        refresh_all(root)
        if self.peek()[0] != "end":
            raise ListNotationError(self.text, self.peek()[2], "text after the end of the tree")
        for node in tree.nodes():
            if node.is_end:
                continue
            below = sum(c.n for c in node.children.values())
            if not node.children:
                raise ListNotationError(self.text, 0, f"path {node.path()!r} has no end node")
            if below != node.n:
                raise ListNotationError(
                    self.text, 0, f"node {node.symbol} at path {node.path()!r} has n = {node.n} "
                    f"but its sub-paths add up to {below}")
        return tree

    def segment(self, parent: Node | None, ends: list[Node]) -> Node:
        """``( node node ... segment segment ... )``; returns the segment's first node."""
        self.expect("(", "'(' opening a segment")
        first: Node | None = None
        last = parent
        while self.peek()[0] == "(" and self.peek(1)[0] == "sym":
            node = self.node(last, ends)
            if first is None:
                first = node
            last = node
        if first is None:
            raise ListNotationError(self.text, self.peek()[2], "a segment must start with a node "
                                    "such as (A 3)")
        while self.peek()[0] == "(":
            if last is not None and last.is_end:
                raise ListNotationError(self.text, self.peek()[2], "nothing can follow an end node")
            self.segment(last, ends)
        self.expect(")", "')' closing the segment")
        return first

    def node(self, parent: Node | None, ends: list[Node]) -> Node:
        start = self.expect("(", "'('")
        symbol = self.expect("sym", "a one-letter symbol")[1]
        if parent is not None and parent.is_end:
            raise ListNotationError(self.text, start[2], "nothing can follow an end node")
        count_token = self.expect("num", "the node's count n")
        count = _integer(self.text, count_token)
        if parent is not None and symbol in parent.children:
            raise ListNotationError(self.text, start[2], f"two sub-paths start with {symbol!r} "
                                    f"after {parent.path()!r}")
        node = Node(symbol, parent)
        if parent is not None:
            parent.children[symbol] = node
        node.n = count
        if symbol == END:
            perf_token = self.expect("num", "the end node's performance")
            if perf_token[1].startswith("@"):
                raise ListNotationError(self.text, perf_token[2], "performance before @trial")
            node.history = [float(perf_token[1])]
            node.performance = node.history[0]
            if self.peek()[0] == "num":
                token = self.expect("num", "@trial")
                if not token[1].startswith("@"):
                    raise ListNotationError(self.text, token[2], "the trial number is written "
                                            "@12")
                node.trial = _integer(self.text, (token[0], token[1][1:], token[2]))
            ends.append(node)
        self.expect(")", "')' closing the node")
        return node


def _integer(text: str, token: tuple[str, str, int]) -> int:
    try:
        value = int(token[1])
    except ValueError:
        raise ListNotationError(text, token[2], f"expected an integer, found {token[1]!r}") from None
    if value < 0:
        raise ListNotationError(text, token[2], "counts and trial numbers are not negative")
    return value
