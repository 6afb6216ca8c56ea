"""Hierarchical task arbitration (Davesne & Barret 1999, §2).

A tree of tasks (P1's *agents*). Each task has a fixed, designer-given list of choices, each a
lower task or a basic behavior, and a binary constraint. Every control cycle the root task
chooses a child, which chooses a child, recursively, down to exactly one behavior, which is
executed (P1 §2.1: "the first call each step is for the master agent").

A task chooses by a rule or by a learner:

* ``rule = "priority"`` (default): the first choice, in the listed order, whose behavior is
  applicable (a sub-task always is);
* ``learner = {type = "...", ...}``: any registered :class:`~ethogram.learner.Learner`, bound to
  the task's choices. A learner keeps its choice as long as it likes (P1's
  execute-while-the-perceptive-state-is-unchanged is the perceptive graph's business).

Constraints are conjunctions of observation literals in P1's notation: ``"!bump"`` holds when
``observation["bump"]`` is false, ``"fwl"`` when ``observation["fwl"]`` is true. After each
cycle the tasks that were on the path are checked against the new observation. **Blame**
(P1 §2.3): the deepest task on the path whose constraint fails blames its own decision
(``learner.feedback(failure=True)``); the tasks above it fail *because of* it and blame
nobody. The blamed task of the last cycle is in :attr:`Hierarchy.blamed`.

**Choices in the trace.** A task's learner answers every cycle, but it *chooses* only when its
answer or the rule that gave it changes (P1's execute-while-the-state-is-unchanged repeats an
answer): those cycles' choices, named by the task, are :attr:`Hierarchy.choices`, which the
controller puts in the trace (and so on the ethogram of ``ethogram view``). A task that leaves
the path and comes back chooses anew.

The walk runs every control cycle (P1's learning step), so :meth:`Hierarchy.bind` compiles
what it reads: per task its sub-tasks and choice positions, the priority rule's conditions up
to the first choice that always applies, the constraint's (key, sign) pairs; per path met so
far its decision, its tasks and its blame checks. A cycle on last cycle's path builds nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np

from ethogram.arbiter import Arbiter
from ethogram.behavior import always_applicable
from ethogram.learner import Learner
from ethogram.types import Command, Decision, LearnerChoice

__all__ = ["Hierarchy", "Task", "Literal"]


@attrs.frozen
class Literal:
    """One literal of a constraint: ``key`` must be truthy (or falsy when ``negated``)."""

    key: str
    negated: bool = False

    @classmethod
    def parse(cls, text: str) -> Literal:
        text = text.strip()
        negated = text.startswith("!")
        key = text[1:].strip() if negated else text
        if not key:
            raise ValueError(f"empty literal {text!r}")
        return cls(key, negated)

    def holds(self, observation: Mapping[str, Any]) -> bool:
        try:
            value = observation[self.key]
        except KeyError:
            raise KeyError(
                f"constraint literal {self!s} needs observation key {self.key!r}, which the "
                f"scene does not provide (keys: {', '.join(sorted(observation))})"
            ) from None
        return not bool(value) if self.negated else bool(value)

    def __str__(self) -> str:
        return ("!" if self.negated else "") + self.key


@attrs.define(eq=False)
class Task:
    """One task (agent) of the hierarchy."""

    name: str
    choices: tuple[str, ...]
    constraint: tuple[Literal, ...] = ()
    learner: Learner | None = None
    #: indices of ``choices`` that are behaviors, with the behavior object (priority rule)
    _behaviors: dict[int, Any] = attrs.field(factory=dict)
    _children: tuple[Any, ...] = ()
    # compiled at bind time for the walk (Hierarchy._walk):
    #: per choice, the sub-task, or ``None`` for a behavior
    _subtasks: tuple[Task | None, ...] = ()
    #: the index of each choice (of its first occurrence) for a learner's answer
    _positions: dict[str, int] = attrs.field(factory=dict)
    #: priority rule: the ``(index, behavior)`` pairs to ask in order, then the fallback index
    _conditions: tuple[tuple[int, Any], ...] = ()
    _fallback: int = 0
    #: the constraint as ``(key, negated, literal)`` triples
    _checks: tuple[tuple[str, bool, Literal], ...] = ()
    #: the learner's last reported ``(option, criterion)`` while the task stays on the path
    _said: tuple[str, str] | None = None

    def satisfied(self, observation: Mapping[str, Any]) -> bool:
        for literal in self.constraint:
            if not literal.holds(observation):
                return False
        return True


@attrs.define
class Hierarchy(Arbiter):
    """A tree of tasks choosing recursively down to one behavior.

    Args:
        root: the name of the master task.
        tasks: ``{name: {choices = [...], constraint = [...], learner = {...}}}``; a learner
            table is a component reference (``type`` plus parameters).
    """

    name: ClassVar[str] = "hierarchy"
    uses_proposals: ClassVar[bool] = False

    root: str
    tasks: dict[str, Any]

    #: the task blamed for a failure at the start of the last cycle, or ``None``
    blamed: str | None = attrs.field(init=False, default=None)
    _tasks: dict[str, Task] = attrs.field(init=False, factory=dict)
    #: the tasks on the last cycle's path, root first
    _path: tuple[Task, ...] = attrs.field(init=False, default=())
    #: the blame rule's checks of that path (see :meth:`_checks_of`)
    _blame_checks: tuple[tuple[Task, str, bool, Literal], ...] = attrs.field(init=False,
                                                                           default=())
    #: per path (the choice indices from the root, as digits of a number in base ``_width``):
    #: its decision, tasks and blame checks
    _cache: dict[int, tuple[Decision, tuple[Task, ...], tuple[Any, ...]]] = attrs.field(
        init=False, factory=dict)
    #: the choices of the tasks' learners in the last walk (see :attr:`Arbiter.choices`)
    choices: tuple[LearnerChoice, ...] = attrs.field(init=False, default=())
    #: the walk's list of them, reused
    _made: list[LearnerChoice] = attrs.field(init=False, factory=list)
    _root: Task | None = attrs.field(init=False, default=None)
    _width: int = attrs.field(init=False, default=2)
    #: whether ``select`` is this class's (then the controller's fast path need not build lists)
    _plain: bool = attrs.field(init=False, default=True)

    @classmethod
    def conformance_case(cls):
        """An arbiter, behaviors and observations for :func:`ethogram.testing.check_arbiter`."""
        from ethogram.learners import RandomChoice
        from ethogram.testing import _dummy_behaviors

        tasks = {"top": {"choices": ["low", "c"], "constraint": ["!bump"]},
                 "low": {"choices": ["a", "b"], "constraint": ["!bump"],
                         "learner": RandomChoice()}}
        return cls(root="top", tasks=tasks), _dummy_behaviors(), [{"bump": False}, {"bump": True}]

    @classmethod
    def from_params(cls, params: Mapping[str, Any], create: Callable[..., Any]) -> Hierarchy:
        """Build from spec parameters; ``create(kind, table, key)`` resolves learner tables."""
        params = dict(params)
        tasks = params.get("tasks")
        if isinstance(tasks, Mapping):
            resolved = {}
            for tname, table in tasks.items():
                if isinstance(table, Mapping) and isinstance(table.get("learner"), Mapping):
                    table = dict(table)
                    table["learner"] = create("learner", table["learner"], f"tasks.{tname}.learner")
                resolved[tname] = table
            params["tasks"] = resolved
        return cls(**params)

    def observes(self) -> tuple[str, ...]:
        """The keys of every task's constraint literals."""
        return tuple(dict.fromkeys(lit.key for task in getattr(self, "_tasks", {}).values()
                                   for lit in task.constraint))

    def bind(self, behaviors: Mapping[str, Any]) -> None:
        super().bind(behaviors)
        if not isinstance(self.tasks, Mapping) or not self.tasks:
            raise ValueError("tasks: give at least one task table")
        if self.root not in self.tasks:
            raise ValueError(f"root: {self.root!r} is not one of the tasks ({', '.join(self.tasks)})")
        built: dict[str, Task] = {}
        for tname, table in self.tasks.items():
            if tname in behaviors:
                raise ValueError(f"tasks.{tname}: a behavior has the same name; rename the task")
            if not isinstance(table, Mapping):
                raise ValueError(f"tasks.{tname}: expected a table with 'choices'")
            unknown = set(table) - {"choices", "constraint", "learner"}
            if unknown:
                raise ValueError(f"tasks.{tname}.{sorted(unknown)[0]}: unknown key; "
                                 f"a task takes choices, constraint, learner")
            choices = table.get("choices")
            if not choices or not all(isinstance(c, str) for c in choices):
                raise ValueError(f"tasks.{tname}.choices: give a non-empty list of names")
            for c in choices:
                if c not in behaviors and c not in self.tasks:
                    raise ValueError(f"tasks.{tname}.choices: {c!r} is neither a behavior nor a "
                                     f"task (behaviors: {', '.join(behaviors)})")
            try:
                constraint = tuple(Literal.parse(x) for x in table.get("constraint", ()))
            except (ValueError, AttributeError) as exc:
                raise ValueError(f"tasks.{tname}.constraint: {exc}") from None
            learner = table.get("learner")
            if learner is not None and not isinstance(learner, Learner):
                raise ValueError(f"tasks.{tname}.learner: expected a learner component")
            built[tname] = Task(tname, tuple(choices), constraint, learner)
        for task in built.values():
            task._children = tuple(built.get(c, behaviors.get(c)) for c in task.choices)
            task._behaviors = {i: behaviors[c] for i, c in enumerate(task.choices) if c in behaviors}
            if task.learner is not None:
                task.learner.bind(task.choices)
            self._compile(task)
        self._check_acyclic(built)
        self._tasks = built
        self._root = built[self.root]
        self._width = 1 + max(len(t.choices) for t in built.values())
        self._cache = {}
        self._plain = type(self).select is Hierarchy.select

    @staticmethod
    def _compile(task: Task) -> None:
        """What the walk reads of ``task``, precomputed (the same answers as the plain rules)."""
        task._subtasks = tuple(c if isinstance(c, Task) else None for c in task._children)
        task._positions = {}
        for i, c in enumerate(task.choices):
            task._positions.setdefault(c, i)
        # the priority rule stops at the first sub-task or always-applicable behavior
        conditions = []
        task._fallback = len(task.choices) - 1
        for i in range(len(task.choices)):
            behavior = task._behaviors.get(i)
            if behavior is None or always_applicable(behavior):
                task._fallback = i
                break
            conditions.append((i, behavior))
        task._conditions = tuple(conditions)
        task._checks = tuple((lit.key, lit.negated, lit) for lit in task.constraint)

    def _check_acyclic(self, tasks: Mapping[str, Task]) -> None:
        state: dict[str, int] = {}

        def visit(name: str, trail: tuple[str, ...]) -> None:
            if state.get(name) == 2:
                return
            if state.get(name) == 1:
                raise ValueError(f"tasks: cycle {' -> '.join(trail + (name,))}")
            state[name] = 1
            for c in tasks[name].choices:
                if c in tasks:
                    visit(c, trail + (name,))
            state[name] = 2

        for name in tasks:
            visit(name, ())

    def learners(self) -> Mapping[str, Learner]:
        return {n: t.learner for n, t in self._tasks.items() if t.learner is not None}

    def feedback(self, reward: float = 0.0, *, failure: bool = False) -> None:
        """Ignored: a hierarchy's tasks learn from their own constraints (the blame rule)."""

    def conclude(self, observation: Mapping[str, Any]) -> None:
        """The episode ended: blame a failure the final observation shows, release every task."""
        self.blamed = self._blame(observation)
        for task in self._path:
            if task.learner is not None:
                task.learner.release()
            task._said = None
        self._path = self._blame_checks = ()
        self.choices = ()

    def satisfied(self, task: str, observation: Mapping[str, Any]) -> bool:
        """Whether ``task``'s constraint holds in ``observation``."""
        return self._tasks[task].satisfied(observation)

    def reset(self, rng: np.random.Generator) -> None:
        self._path = self._blame_checks = ()
        self.blamed = None
        self.choices = ()
        for task in self._tasks.values():
            task._said = None

    def select(
        self,
        observation: Mapping[str, Any],
        active: Sequence[bool],
        proposals: Sequence[Command | None],
    ) -> Decision:
        return self._walk(observation)

    def select_masked(
        self,
        observation: Mapping[str, Any],
        active_mask: int,
        proposal_mask: int,
        lists: Callable[[int, int], tuple[list[bool], list[Command | None]]],
    ) -> Decision:
        """:meth:`select` on the controller's fast path: a task tree decides from the
        observation alone (its rules and learners), so the lists are not built — unless a
        subclass's own ``select`` may read them."""
        if not self._plain:
            return self.select(observation, *lists(active_mask, proposal_mask))
        return self._walk(observation)

    def _walk(self, observation: Mapping[str, Any]) -> Decision:
        """Blame the last cycle's failure, then walk the tree from the root to a behavior."""
        self.blamed = self._blame(observation)
        task = self._root
        width = self._width
        key = 0
        made = self._made
        if made:
            made.clear()
        while True:
            learner = task.learner
            if learner is not None:
                option = learner.choose(observation)
                try:
                    index = task._positions[option]
                except KeyError:
                    raise ValueError(f"tasks.{task.name}.learner chose {option!r}, not one of "
                                     f"the task's choices {task.choices}") from None
                said = task._said
                if said is None or said[0] != option or said[1] != learner.last_criterion:
                    task._said = (option, learner.last_criterion)
                    made.append(LearnerChoice(task.name, option, learner.last_criterion,
                                              learner.last_values))
            else:
                index = task._fallback
                for i, behavior in task._conditions:
                    if behavior.applicable(observation):
                        index = i
                        break
            key = key * width + index + 1
            child = task._subtasks[index]
            if child is None:
                break
            task = child
        entry = self._cache.get(key)
        if entry is None:
            entry = self._cache[key] = self._entry(key)
        decision, path, checks = entry
        previous = self._path
        if previous is not path:
            for old in previous:
                if old not in path and old.learner is not None:
                    old.learner.release()
                    old._said = None  # back on the path, its first choice is a new one
            self._path = path
            self._blame_checks = checks
        self.choices = tuple(made) if made else ()
        return decision

    def _entry(self, key: int) -> tuple[Decision, tuple[Task, ...], tuple[Any, ...]]:
        """The decision, tasks and blame checks of the path whose choice indices ``key``
        spells."""
        indices = []
        while key:
            key, digit = divmod(key, self._width)
            indices.append(digit - 1)
        task = self._root
        path = []
        for index in reversed(indices):
            path.append(task)
            child = task._subtasks[index]
            if child is None:
                break
            task = child
        names = tuple(t.name for t in path)
        return Decision(task.choices[index], (), names), tuple(path), self._checks_of(path)

    @staticmethod
    def _checks_of(path: Sequence[Task]) -> tuple[tuple[Task, str, bool, Literal], ...]:
        """The blame rule's literals for ``path``, one loop's worth: ``(task, key, negated,
        literal)`` deepest task first, each task's in its order. A literal a deeper task
        already checked is left out: had it failed, the deeper task would have been blamed
        (observations are read, never changed, by a check)."""
        checks = []
        seen = set()
        for task in reversed(path):
            for key, negated, literal in task._checks:
                if (key, negated) not in seen:
                    seen.add((key, negated))
                    checks.append((task, key, negated, literal))
        return tuple(checks)

    def _blame(self, observation: Mapping[str, Any]) -> str | None:
        """The deepest task of the last path whose constraint fails now blames its decision."""
        for task, key, negated, literal in self._blame_checks:
            try:
                value = observation[key]
            except KeyError:
                literal.holds(observation)  # raises the error naming the missing key
                raise
            if value if negated else not value:
                if task.learner is not None:
                    task.learner.feedback(failure=True)
                return task.name
        return None
