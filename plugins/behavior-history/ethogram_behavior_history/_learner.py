"""Learning from the history of behavior use (Michaud & Mataric 1998, §2).

The learner watches the controller's symbol stream (``observe`` every cycle) and builds one
:class:`~ethogram_behavior_history.HistoryTree` per task. When control passes to a
maintenance behavior it recommends an option — :data:`ethogram.OBSERVE` or one alternative
behavior, which the controller then activates for its preset time — by comparing eval(t)
(Relation 1) with the expected performance E(eval) at that node (Relations 2, 3):

1. eval(t) >= E(eval): the sub-path with the best E_i(eval) (TM, Try Maximum). With a single
   sub-path, the best option of the nearest junction along it, once all its options were
   tried there.
2. eval(t) < E(eval) and untried options at this node: one of them at random (UO).
3. otherwise the best option of the Global Options Table (GOT).

A new path has E(eval) = 0 and gets the default, Observe. When a trial of a task ends (the
task changes or the run's trial ends) eval(T) is stored in the path's end node and averaged
into the GOT for every option recommended during it, TT is updated, and the oldest paths are
forgotten while more than ``deletion_threshold`` are stored (§2.4).

P2 evaluates the recommendation at every cycle spent at a maintenance node (§3: "at each time
step ... if the current node is a maintenance-node, the expected performance is evaluated"):
TM recommends on arrival, and UO or GOT override it if eval(t) falls below E(eval) while the
robot is still there — which is how the learner comes to explore at all, since eval(t) is
usually high when a maintenance behavior takes over and drops while it keeps control. The
kernel supports this through a decision point with ``when = "cycle"``: the learner is then
asked every cycle, answers Observe with an empty criterion ("hold") when nothing is due,
recommends in the cycle after a maintenance behavior took control and overrides when due.

With ``when = "maintenance"`` the kernel asks once, in the cycle control passes to the
maintenance behavior and before that cycle's symbol reaches the learner; the learner answers
for the position the symbol will lead to (the child of the current node with the maintenance
symbol last seen; exact with one maintenance behavior, as in P2). No override can reach the
robot then. ``mode = "auto"`` (the default) tells the two apart from the pattern of calls.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar, Literal, NamedTuple

import attrs
import numpy as np

from ethogram.behavior import Behavior, task_of
from ethogram.errors import suggest
from ethogram.learner import Learner
from ethogram.types import OBSERVE, BehaviorKind, TraceEntry

from ethogram_behavior_history._evaluation import DURATION_MEMORY, TaskClock, TaskDurations
from ethogram_behavior_history._got import GlobalOptionsTable
from ethogram_behavior_history._tree import (
    PERFORMANCE_MEMORY,
    HistoryTree,
    Node,
    expectations_at,
    format_number,
    subtree_mass,
)

__all__ = [
    "BehaviorHistory",
    "Choice",
    "DELETION_THRESHOLD",
    "PAPER_SYMBOLS",
    "TASK_NAMES",
    "STATE_FORMAT",
    "READABLE_FORMATS",
    "upgrade_state",
]

#: Paths stored per tree before the oldest is deleted (Michaud & Mataric 1998, §2.4, §4.1).
DELETION_THRESHOLD = 25
#: Kinds of the paper's symbols (§3, Fig. 3), used only for trace entries without a kind.
PAPER_SYMBOLS = {"S": "task", "H": "task", "A": "maintenance",
                 "F": "alternative", "R": "alternative", "T": "alternative"}
#: Names of the paper's tasks, for describe() and tables.
TASK_NAMES = {"S": "Searching", "H": "Homing"}
#: Version of the state_dict layout.
STATE_FORMAT = 3  # 2: the trial log and choice trace left the state (see records());
# 3: trees as segments (HistoryTree.to_segments), not one row per node
#: State formats :meth:`BehaviorHistory.load_state_dict` reads (2: trees as node rows; a
#: format-1 state is first made format 2 by :func:`upgrade_state`).
READABLE_FORMATS = (2, 3)


def upgrade_state(state: Mapping[str, Any]) -> Mapping[str, Any]:
    """``state`` in the current layout: a format-1 state (choice trace and trial log inside
    it, as checkpoints written before format 2 hold them) becomes format 2 with both as its
    not-yet-handed-out records, so an older run directory still restores, resumes and reports
    the same learner; any other state is returned as it is."""
    if not isinstance(state, Mapping) or state.get("format") != 1 or "unsent" in state:
        return state
    upgraded = {k: v for k, v in state.items() if k not in ("choices", "log")}
    upgraded["format"] = 2
    upgraded["unsent"] = (
        [{"choice": list(c)} for c in state.get("choices", ())]
        + [{"task": task, "trial_log": dict(record)}
           for task, records in (state.get("log") or {}).items() for record in records])
    return upgraded


_TASK = BehaviorKind.TASK
_MAINTENANCE = BehaviorKind.MAINTENANCE
_ALTERNATIVE = BehaviorKind.ALTERNATIVE


class Choice(NamedTuple):
    """One recommendation, as in the trace of P2 Fig. 15."""

    #: the run's trial (as given to ``begin_trial``)
    run_trial: int
    #: the task whose tree the choice was made in
    task: str
    #: the trial number of that task (1-based, as stored in end nodes)
    trial: int
    option: str
    #: ``"TM"``, ``"UO"``, ``"GOT"`` or ``"default"``
    criterion: str
    #: eval(t) at the moment of the choice, %
    eval: float
    #: E(eval) at the position of the choice, %
    expected: float
    #: the symbols from the root to the position
    position: str

    def format(self) -> str:
        """``(12 rest TM 64 58)``: trial, option, criterion, eval(t), E(eval) as in Fig. 15."""
        return (f"({self.trial} {self.option} {self.criterion} {self.eval:.0f} "
                f"{self.expected:.0f})")


def _kinds(value: Mapping[str, str]) -> dict[str, BehaviorKind]:
    out = {}
    for symbol, kind in value.items():
        try:
            out[str(symbol)] = BehaviorKind(kind)
        except ValueError:
            raise ValueError(f"kinds.{symbol}: {kind!r} is not a behavior kind (use one of "
                             f"{', '.join(k.value for k in BehaviorKind)})") from None
    return out


def _positive(instance: Any, attribute: attrs.Attribute, value: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{attribute.name}: expected a positive integer, got {value!r}")


# setattr hooks off: validators run at construction only, and the per-cycle bookkeeping does
# not pay attrs' __setattr__ (measured: 0.3 us of 0.75 us per observed cycle)
@attrs.define(eq=False, on_setattr=attrs.setters.NO_OP)
class BehaviorHistory(Learner):
    """Michaud & Mataric's history-of-behavior-use learner.

    Args:
        deletion_threshold: d, the number of different paths a tree keeps (§2.4).
        performance_memory: reuses an end node's performance is averaged over (§2.1).
        duration_memory: trials TT is averaged over (§2.2).
        mode: ``"maintenance"`` for a decision point with ``when = "maintenance"`` (asked when
            control passes to a maintenance behavior), ``"cycle"`` for ``when = "cycle"``
            (asked every cycle; enables the UO/GOT override of a TM recommendation), ``"auto"``
            to recognise which from the calls (asked in two consecutive cycles: "cycle").
        symbols: trace symbols of the options (``{"follow_side": "F"}``); options not given
            here are learned from the trace the first time they are in use.
        kinds: kinds of symbols for trace entries that carry none (hand-made streams).
        trace_limit: recommendations kept in the choice trace (the oldest are dropped).
        tasks: the task letters that have a tree (e.g. ``["S", "H"]``); a task-behavior with
            another symbol counts as use of the current task and is recorded with its letter
            (P2 §3: task-behavior use is recorded by the task type). Empty: every
            task-behavior symbol is a task.
        task_behaviors: the task each task-behavior *activates* ({"searching_block": "S",
            "homing": "H", "drop_block": "H"}). When given, the current task is the one of the
            first of these in the trace's active behaviors (none: no task, nothing recorded),
            and every task-behavior in use is recorded with that task's letter — P2 §3: "separate
            learning trees are used for each task, determined by the activated task-behavior".
            Overrides ``tasks``.
    """

    name: ClassVar[str] = "behavior_history"

    deletion_threshold: int = attrs.field(default=DELETION_THRESHOLD, validator=_positive)
    performance_memory: int = attrs.field(default=PERFORMANCE_MEMORY, validator=_positive)
    duration_memory: int = attrs.field(default=DURATION_MEMORY, validator=_positive)
    mode: Literal["auto", "maintenance", "cycle"] = attrs.field(
        default="auto", validator=attrs.validators.in_(("auto", "maintenance", "cycle")))
    symbols: dict[str, str] = attrs.field(factory=dict)
    kinds: dict[str, str] = attrs.field(factory=lambda: dict(PAPER_SYMBOLS))
    trace_limit: int = attrs.field(default=10_000, validator=_positive)
    tasks: list[str] = attrs.field(factory=list)
    task_behaviors: dict[str, str] = attrs.field(factory=dict)

    #: one tree per task symbol
    trees: dict[str, HistoryTree] = attrs.field(init=False, factory=dict)
    #: one Global Options Table per task symbol
    got: dict[str, GlobalOptionsTable] = attrs.field(init=False, factory=dict)
    #: recommendations, oldest first (see :meth:`choice_trace`)
    choices: list[Choice] = attrs.field(init=False, factory=list)
    #: per task, one record per finished trial of the task (see :meth:`trial_log`)
    log: dict[str, list[dict[str, Any]]] = attrs.field(init=False, factory=dict)
    #: choices and trial records not yet handed out by :meth:`records`
    _unsent: list[dict[str, Any]] = attrs.field(init=False, factory=list)

    _rng: np.random.Generator = attrs.field(init=False, factory=lambda: np.random.default_rng(0))
    _fallback: dict[str, BehaviorKind] = attrs.field(init=False, factory=dict)
    _durations: dict[str, TaskDurations] = attrs.field(init=False, factory=dict)
    _task_trials: dict[str, int] = attrs.field(init=False, factory=dict)
    _symbol_option: dict[str, str] = attrs.field(init=False, factory=dict)
    _symbol_kind: dict[str, BehaviorKind] = attrs.field(init=False, factory=dict)
    _last_maintenance: str | None = attrs.field(init=False, default=None)
    _run_trial: int = attrs.field(init=False, default=0)
    # the trial of a task in progress
    _task: str | None = attrs.field(init=False, default=None)
    _node: Node | None = attrs.field(init=False, default=None)
    _clock: TaskClock = attrs.field(init=False, factory=TaskClock)
    _recommended: list[str] = attrs.field(init=False, factory=list)
    _added: int = attrs.field(init=False, default=0)
    #: [node, criterion, E(eval), overridden] of the last recommendation at a maintenance node
    _visit: list[Any] | None = attrs.field(init=False, default=None)
    _pending: list[Any] | None = attrs.field(init=False, default=None)
    _due: bool = attrs.field(init=False, default=False)
    # recognising how the learner is asked (mode "auto")
    _detected: str | None = attrs.field(init=False, default=None)
    _observed: int = attrs.field(init=False, default=0)
    _last_ask: int = attrs.field(init=False, default=-2)
    _streak: int = attrs.field(init=False, default=0)
    _last_kind: BehaviorKind | None = attrs.field(init=False, default=None)

    def __attrs_post_init__(self) -> None:
        self._fallback = _kinds(self.kinds)
        self._tasks = frozenset(str(t) for t in self.tasks)
        self._task_of = {str(b): str(t) for b, t in self.task_behaviors.items()}
        for behavior, task in self._task_of.items():
            if len(task) != 1:
                raise ValueError(f"task_behaviors.{behavior}: the task is one letter, e.g. "
                                 f"'S', got {task!r}")
        self.options = (OBSERVE,)
        self._option_set = frozenset(self.options)

    # --- conformance --------------------------------------------------------------------------

    @classmethod
    def conformance_options(cls) -> tuple[str, ...]:
        """The options of the paper's forager (§3)."""
        return (OBSERVE, "follow_side", "rest", "turn_randomly")

    # --- protocol -----------------------------------------------------------------------------

    def bind_behaviors(self, behaviors: Mapping[str, Behavior]) -> None:
        """Check ``task_behaviors`` and ``tasks`` against the robot, or derive them.

        Given ``task_behaviors``, each must name a task-behavior of the robot. Given neither,
        the task each task-behavior activates is derived from the behaviors
        (:func:`ethogram.behavior.task_of`: its declared ``task``, else its symbol if it has an
        activation condition of its own) — for P2's forager that is Searching-block -> S,
        Homing and Drop-block -> H, Velocity-control serving either (§3). Without any
        task-behavior that activates a task (hand-made streams), every task-behavior symbol
        is a task, as before.
        """
        tasks = {n: b for n, b in behaviors.items() if b.kind is _TASK}
        for name in self._task_of:
            if name not in behaviors:
                close = suggest(name, tasks)
                hint = f"did you mean {close!r}? " if close else ""
                raise ValueError(f"task_behaviors.{name}: not a behavior of this robot; {hint}"
                                 f"its task-behaviors are {', '.join(tasks) or 'none'}")
            if name not in tasks:
                raise ValueError(f"task_behaviors.{name}: is a {behaviors[name].kind} "
                                 f"behavior; only task-behaviors activate a task (its "
                                 f"task-behaviors are {', '.join(tasks) or 'none'})")
        letters = {b.symbol for b in tasks.values()} | {t for b in tasks.values()
                                                         if (t := task_of(b))}
        letters |= set(self._task_of.values())
        for letter in self._tasks:
            if letter not in letters:
                raise ValueError(f"tasks: {letter!r} is no task of this robot's "
                                 f"task-behaviors (their symbols and tasks: "
                                 f"{', '.join(sorted(letters)) or 'none'})")
        if not self._task_of and not self._tasks:
            self._task_of = {n: t for n, b in tasks.items() if (t := task_of(b))}

    def bind(self, options: Sequence[str]) -> None:
        options = tuple(options)
        if OBSERVE not in options:
            raise ValueError(f"options: the behavior-history learner needs {OBSERVE!r} among "
                             f"its options (the default on new paths, Michaud & Mataric 1998, "
                             f"§2.3); got {list(options)}")
        if len(set(options)) != len(options):
            raise ValueError(f"options: {list(options)} names an option twice")
        self.options = options
        self._option_set = frozenset(options)
        for option, symbol in self.symbols.items():
            if option not in self._option_set:
                raise ValueError(f"symbols.{option}: not one of the options {list(options)}")
            self._symbol_option[symbol] = option
            self._symbol_kind.setdefault(symbol, _ALTERNATIVE)

    def reset(self, rng: np.random.Generator) -> None:
        """Start a run afresh: empty trees and tables, all randomness from ``rng``."""
        self._rng = rng
        self.trees = {}
        self.got = {}
        self.choices = []
        self.log = {}
        self._unsent = []
        self._durations = {}
        self._task_trials = {}
        self._symbol_option = {s: o for o, s in self.symbols.items()}
        self._symbol_kind = {s: _ALTERNATIVE for s in self.symbols.values()}
        self._last_maintenance = None
        self._run_trial = 0
        self._detected = None
        self._observed = 0
        self._last_ask = -2
        self._streak = 0
        self._last_kind = None
        self._abandon()

    def begin_trial(self, trial: int) -> None:
        if self._task is not None:
            self._end_task()
        self._run_trial = int(trial)

    def end_trial(self, outcome: Mapping[str, float]) -> None:
        """The run's trial ended: the trial of the task in progress ends with it."""
        if self._task is not None:
            self._end_task()

    def observe(self, entry: TraceEntry) -> None:
        """Follow (or grow) the tree with the symbol of the behavior in use this cycle."""
        symbol = entry.symbol
        kind = entry.kind
        self._observed += 1
        if kind is None:
            kind = self._fallback.get(symbol) if symbol else None
        self._last_kind = kind
        task_of = self._task_of
        if task_of:
            # The task is the one whose task-behavior is activated (P2 §3); any task-behavior
            # in use is recorded with that task's letter.
            task = None
            for name in entry.active:
                task = task_of.get(name)
                if task is not None:
                    break
            if task != self._task:
                if self._task is not None:
                    self._end_task()
                if task is not None:
                    self._start_task(task)
            if task is None:
                return  # no task activated (e.g. the 10 s after a drop): nothing to grow
            if kind is _TASK:
                symbol = task
        elif kind is _TASK:
            if self._tasks and symbol not in self._tasks:
                if self._task is None:
                    return  # a task-behavior of no known task yet: nothing to grow
                symbol = self._task
            if symbol != self._task:
                if self._task is not None:
                    self._end_task()
                self._start_task(symbol)
        elif self._task is None:
            return  # before the first task-behavior of the trial: no tree to grow
        if kind is None:  # nobody in control, or a symbol of unknown kind
            self._clock.tick(False, False)
            return
        self._clock.tick(kind is _TASK, kind is _MAINTENANCE)
        node = self._node
        if symbol != node.symbol:
            child = node.children.get(symbol)
            if child is None:
                child = self.trees[self._task].step(node, symbol)[0]
                self._added += 1
                self._symbol_kind.setdefault(symbol, kind)
            self._node = child
            if kind is _MAINTENANCE:
                self._last_maintenance = symbol
                self._due = True
                self._visit = None
            elif kind is _ALTERNATIVE and symbol not in self._symbol_option:
                if entry.behavior in self._option_set and entry.behavior != OBSERVE:
                    self._symbol_option[symbol] = entry.behavior
        if self._pending is not None:
            self._pending[0] = self._node
            self._visit = self._pending
            self._pending = None
            self._due = False

    def choose(self, observation: Mapping[str, Any]) -> str:
        """The recommendation at the maintenance node being entered (see the module doc)."""
        if self._asked_every_cycle():
            return self._choose_every_cycle()
        if self._task is None:  # no tree to answer from yet
            self.last_criterion = "default"
            self.last_values = (("eval", 0.0), ("E(eval)", 0.0))
            return OBSERVE
        node = self._anticipate()
        option = self._recommend(node)
        self._pending = [node, self.last_criterion, self.last_values[1][1], False]
        return option

    def reconsider(self, observation: Mapping[str, Any] | None = None) -> str | None:
        """The UO/GOT override of a TM recommendation, if due now (§2.3), else ``None``.

        Due when the robot is still at the maintenance node where TM recommended and eval(t)
        has fallen below E(eval) there; at most once per visit of the node.
        """
        visit = self._visit
        if (visit is None or visit[1] != "TM" or visit[3] or self._task is None
                or visit[0] is not self._node):
            return None
        value = self._eval()
        if value >= visit[2]:
            return None
        visit[3] = True
        groups = self._groups(self._node)
        untried = [o for o in self.options if o not in groups]
        if untried:
            option = untried[int(self._rng.integers(len(untried)))]
            return self._record(option, "UO", value, visit[2], self._node.path())
        option = self._table().choose(self.options, self._previous(), self._rng)
        return self._record(option, "GOT", value, visit[2], self._node.path())

    def state_dict(self) -> dict[str, Any]:
        trees = {}
        indices = {}
        for task, tree in self.trees.items():
            index = tree.row_index()
            indices[task] = index
            trees[task] = tree.to_segments()
        episode = None
        if self._task is not None:
            index = indices[self._task]

            def ref(visit: list[Any] | None) -> list[Any] | None:
                if visit is None:
                    return None
                row = None if visit[0] is None else index[id(visit[0])]
                return [row, visit[1], visit[2], visit[3]]

            episode = {
                "task": self._task,
                "node": index[id(self._node)],
                "clock": self._clock.to_data(),
                "recommended": list(self._recommended),
                "added": self._added,
                "visit": ref(self._visit),
                "pending": ref(self._pending),
                "due": self._due,
            }
        return {
            "format": STATE_FORMAT,
            "rng": self._rng.bit_generator.state,
            "trees": trees,
            "got": {task: table.to_data() for task, table in self.got.items()},
            "durations": {task: list(d.recent) for task, d in self._durations.items()},
            "task_trials": dict(self._task_trials),
            "symbols": dict(self._symbol_option),
            "kinds": {s: k.value for s, k in self._symbol_kind.items()},
            "last_maintenance": self._last_maintenance,
            "run_trial": self._run_trial,
            "asked": [self._detected, self._observed, self._last_ask, self._streak,
                      None if self._last_kind is None else self._last_kind.value],
            "episode": episode,
            # the choice trace and trial log grow with every trial: they leave through
            # records() into the run's append-only learners.jsonl; only what records() has
            # not handed out yet (at most one trial's worth) is kept here
            "unsent": [dict(r) for r in self._unsent],
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        state = upgrade_state(state)
        if state.get("format") not in READABLE_FORMATS:
            raise ValueError(f"behavior_history state: format {state.get('format')!r} is not "
                             f"one of {list(READABLE_FORMATS)}; it was saved by another version "
                             f"of the plugin")
        self._rng.bit_generator.state = state["rng"]
        made = {}
        self.trees = {}
        for task, data in state["trees"].items():
            if state["format"] == 2:
                tree, nodes = HistoryTree.from_data(task, data["nodes"], data["ends"])
            else:
                tree, nodes = HistoryTree.from_segments(task, data)
            self.trees[task] = tree
            made[task] = nodes
        self.got = {t: GlobalOptionsTable.from_data(d) for t, d in state["got"].items()}
        self._durations = {t: TaskDurations(self.duration_memory, r)
                           for t, r in state["durations"].items()}
        self._task_trials = {t: int(n) for t, n in state["task_trials"].items()}
        self._symbol_option = {str(s): str(o) for s, o in state["symbols"].items()}
        self._symbol_kind = {str(s): BehaviorKind(k) for s, k in state["kinds"].items()}
        self._last_maintenance = state["last_maintenance"]
        self._run_trial = int(state["run_trial"])
        detected, observed, last_ask, streak, last_kind = state["asked"]
        self._detected = detected
        self._observed, self._last_ask, self._streak = int(observed), int(last_ask), int(streak)
        self._last_kind = None if last_kind is None else BehaviorKind(last_kind)
        self.choices, self.log, self._unsent = [], {}, []
        self.replay_records(state["unsent"])
        self._unsent = [dict(r) for r in state["unsent"]]
        self._abandon()
        episode = state["episode"]
        if episode is not None:
            task = episode["task"]
            nodes = made[task]

            def deref(visit: Sequence[Any] | None) -> list[Any] | None:
                if visit is None:
                    return None
                node = None if visit[0] is None else nodes[visit[0]]
                return [node, str(visit[1]), float(visit[2]), bool(visit[3])]

            self._task = task
            self._node = nodes[episode["node"]]
            self._clock = TaskClock.from_data(episode["clock"])
            self._recommended = [str(o) for o in episode["recommended"]]
            self._added = int(episode["added"])
            self._visit = deref(episode["visit"])
            self._pending = deref(episode["pending"])
            self._due = bool(episode["due"])

    def records(self) -> list[dict[str, Any]]:
        """The choices (``{"choice": [...]}``) and per-trial log records (``{"task", "trial_log"}``)
        made since the last call; :meth:`replay_records` puts them back into a learner restored
        from a state (for figures and reports)."""
        out, self._unsent = self._unsent, []
        return out

    def replay_records(self, records: Sequence[Mapping[str, Any]]) -> None:
        """Append records from :meth:`records` to this learner's choice trace and trial log."""
        for record in records:
            if "choice" in record:
                c = record["choice"]
                self.choices.append(Choice(int(c[0]), str(c[1]), int(c[2]), str(c[3]), str(c[4]),
                                           float(c[5]), float(c[6]), str(c[7])))
            else:
                self.log.setdefault(str(record["task"]), []).append(dict(record["trial_log"]))
        if len(self.choices) > self.trace_limit:
            del self.choices[: len(self.choices) - self.trace_limit]

    def describe(self) -> str:
        """Every tree in list notation with its counts, and its Global Options Table."""
        if not self.trees:
            return "behavior history: no trial of any task observed yet"
        parts = []
        for task, tree in self.trees.items():
            name = TASK_NAMES.get(task, task)
            durations = self._durations.get(task)
            tt = durations.mean if durations is not None else 0.0
            parts.append(f"{name} task tree ({task}): {tree.node_count()} nodes, {tree.paths} "
                         f"paths, {self._task_trials.get(task, 0)} trials, TT = {tt:.1f} cycles")
            parts.append(tree.to_list_notation(digits=1))
            junction = self.first_junction(task)
            if junction is not None:
                values = ", ".join(f"{o} {format_number(round(v, 1))}"
                                   for o, v in self.option_expectations(junction).items())
                parts.append(f"first junction {junction.path()}: E(eval) "
                             f"{expectations_at(junction).total:.1f}; E_i: {values}")
            parts.append(self.got_table(task))
            parts.append("")
        return "\n".join(parts).rstrip()

    # --- reading what was learned -------------------------------------------------------------

    def choice_trace(self, task: str | None = None) -> list[Choice]:
        """Recommendations made (all tasks, or one), oldest first."""
        return [c for c in self.choices if task is None or c.task == task]

    def format_choices(self, task: str | None = None, trials: Sequence[int] | None = None,
                       per_line: int = 4, *, defaults: bool = True) -> str:
        """The choice trace in the manner of Fig. 15 (``defaults=False``: without the default
        Observe of new paths, which carries no expectation)."""
        chosen = [c for c in self.choice_trace(task) if (trials is None or c.trial in trials)
                  and (defaults or c.criterion != "default")]
        items = [c.format() for c in chosen]
        return "\n".join(" ".join(items[i: i + per_line]) for i in range(0, len(items), per_line))

    def got_table(self, task: str) -> str:
        """The Global Options Table of ``task`` as text (P2 Tables 1 and 2)."""
        table = self.got.get(task, GlobalOptionsTable())
        return table.format(self.options)

    def trial_log(self, task: str) -> list[dict[str, Any]]:
        """Per finished trial of ``task``: trial, run_trial, cycles, eval, TT, nodes, paths,
        added, deleted, junction (path), E (E(eval) there) and E_i (per option)."""
        return list(self.log.get(task, []))

    def option_expectations(self, node: Node) -> dict[str, float]:
        """E_i(eval) at ``node`` per option (sub-paths grouped by the option they show)."""
        return {o: mass / n for o, (mass, n) in self._groups(node).items()}

    def first_junction(self, task: str) -> Node | None:
        """The first maintenance node with more than one option stored, following the most
        used sub-path from the root (the junction of Figs. 9 and 11); else the first
        maintenance node on that walk. Paths that end before any maintenance node (a trial
        without interference) are not followed: they hold no decision."""
        tree = self.trees.get(task)
        if tree is None or tree.root is None:
            return None
        node = tree.root
        first = None
        while not node.is_end:
            if self._is_maintenance(node.symbol):
                if first is None:
                    first = node
                if len(self._groups(node)) > 1:
                    return node
            counted = [c for c in node.children.values() if c.n > 0 and not c.is_end]
            if not counted:
                break
            node = max(counted, key=lambda c: c.n)
        return first

    def option_of(self, symbol: str) -> str:
        """The option a sub-path starting with ``symbol`` shows: an alternative behavior, or
        Observe for anything else (a task, a maintenance behavior, the end)."""
        return self._symbol_option.get(symbol, OBSERVE)

    def adopt(self, tree: HistoryTree, *, trials: int | None = None) -> None:
        """Use ``tree`` (e.g. parsed from list notation) as the tree of its task.

        Args:
            tree: the tree; its root symbol names the task.
            trials: trials of the task already done (default: the largest trial number in
                the tree's end nodes, or its number of stored trials).
        """
        if self._task == tree.task:
            raise ValueError(f"cannot replace the {tree.task} tree while a trial of that task "
                             f"is in progress; call it between trials")
        self.trees[tree.task] = tree
        self._tables(tree.task)
        if trials is None:
            known = [e.trial for e in tree.ends() if e.trial is not None]
            trials = max(known) if known else (0 if tree.root is None else tree.root.n)
        self._task_trials[tree.task] = int(trials)

    # --- internals ----------------------------------------------------------------------------

    def _tables(self, task: str) -> None:
        if task not in self.got:
            self.got[task] = GlobalOptionsTable()
        if task not in self._durations:
            self._durations[task] = TaskDurations(self.duration_memory)
        self._task_trials.setdefault(task, 0)
        self.log.setdefault(task, [])
        self._symbol_kind.setdefault(task, _TASK)

    def _abandon(self) -> None:
        self._task = None
        self._node = None
        self._clock = TaskClock()
        self._recommended = []
        self._added = 0
        self._visit = None
        self._pending = None
        self._due = False

    def _start_task(self, task: str) -> None:
        tree = self.trees.get(task)
        if tree is None:
            tree = self.trees[task] = HistoryTree(task)
        self._tables(task)
        self._abandon()
        created = tree.root is None
        self._task = task
        self._node = tree.start()
        self._added = 1 if created else 0

    def _end_task(self) -> None:
        """Store the trial of the task in progress: end node, TT, GOT, forgetting (§2)."""
        task = self._task
        tree = self.trees[task]
        durations = self._durations[task]
        performance = self._clock.eval(durations.mean)
        trial = self._task_trials[task] + 1
        self._task_trials[task] = trial
        _end, new = tree.complete(self._node, performance, trial, self.performance_memory)
        deleted = tree.forget(self.deletion_threshold)
        durations.add(self._clock.t)
        used = list(dict.fromkeys(self._recommended))
        self.got[task].update(used, performance)
        junction = self.first_junction(task)
        record = {
            "trial": trial,
            "run_trial": self._run_trial,
            "cycles": self._clock.t,
            "eval": performance,
            "TT": durations.mean,
            "nodes": tree.node_count(),
            "paths": tree.paths,
            "added": self._added + (1 if new else 0),
            "deleted": deleted,
            "options": used,
            "junction": None if junction is None else junction.path(),
            "E": 0.0 if junction is None else expectations_at(junction).total,
            "E_i": {} if junction is None else self.option_expectations(junction),
        }
        self.log[task].append(record)
        self._unsent.append({"task": task, "trial_log": record})
        self._abandon()

    def _eval(self) -> float:
        return self._clock.eval(self._durations[self._task].mean)

    def _table(self) -> GlobalOptionsTable:
        return self.got[self._task]

    def _previous(self) -> str | None:
        return self._recommended[-1] if self._recommended else None

    def _is_maintenance(self, symbol: str) -> bool:
        kind = self._symbol_kind.get(symbol) or self._fallback.get(symbol)
        return kind is _MAINTENANCE

    def _anticipate(self) -> Node | None:
        """The maintenance node the cycle being decided leads to (None: a new one)."""
        node = self._node
        m = self._last_maintenance
        if m is not None:
            return node if node.symbol == m else node.children.get(m)
        found = [c for c in node.children.values() if self._is_maintenance(c.symbol)]
        return found[0] if len(found) == 1 else None

    def _groups(self, node: Node) -> dict[str, tuple[float, int]]:
        """Per option, in option order: (sum of eval(T)_j * n_j, n_i) of its sub-paths."""
        sums: dict[str, list[float]] = {}
        for child in node.children.values():
            if child.n <= 0:
                continue
            option = self._symbol_option.get(child.symbol, OBSERVE)
            acc = sums.setdefault(option, [0.0, 0])
            acc[0] += subtree_mass(child)
            acc[1] += child.n
        return {o: (sums[o][0], int(sums[o][1])) for o in self.options if o in sums}

    def _best(self, groups: Mapping[str, tuple[float, int]]) -> str:
        best, best_value = OBSERVE, -1.0
        for option, (mass, n) in groups.items():
            value = mass / n
            if value > best_value:
                best, best_value = option, value
        return best

    def _recommend(self, node: Node | None) -> str:
        value = self._eval()
        position = "" if node is None else node.path()
        groups = {} if node is None else self._groups(node)
        if not groups:
            return self._record(OBSERVE, "default", value, 0.0, position)
        mass = sum(m for m, _n in groups.values())
        n = sum(k for _m, k in groups.values())
        expected = mass / n
        if value >= expected:
            return self._record(self._try_maximum(node, groups), "TM", value, expected, position)
        untried = [o for o in self.options if o not in groups]
        if untried:
            option = untried[int(self._rng.integers(len(untried)))]
            return self._record(option, "UO", value, expected, position)
        option = self._table().choose(self.options, self._previous(), self._rng)
        return self._record(option, "GOT", value, expected, position)

    def _try_maximum(self, node: Node, groups: Mapping[str, tuple[float, int]]) -> str:
        counted = node.counted_children()
        if len(counted) != 1:
            return self._best(groups)
        # A single sub-path: the best option of the nearest junction along it, if every
        # option was tried there (§2.3: explore sooner, keep the tree shallow).
        j = counted[0]
        below = j.counted_children()
        while not j.is_end and len(below) == 1:
            j = below[0]
            below = j.counted_children()
        if not j.is_end and len(below) > 1 and self._is_maintenance(j.symbol):
            there = self._groups(j)
            if all(o in there for o in self.options):
                return self._best(there)
        return self.option_of(counted[0].symbol)

    def _record(self, option: str, criterion: str, value: float, expected: float,
                position: str) -> str:
        self.last_criterion = criterion
        self.last_values = (("eval", value), ("E(eval)", expected))
        if criterion != "default":
            self._recommended.append(option)
        task = self._task or ""
        trial = self._task_trials.get(task, 0) + 1 if task else 0
        choice = Choice(self._run_trial, task, trial, option, criterion, value, expected,
                        position)
        self.choices.append(choice)
        self._unsent.append({"choice": list(choice)})
        if len(self.choices) > self.trace_limit:
            del self.choices[: len(self.choices) - self.trace_limit]
        return option

    @property
    def asked(self) -> str:
        """How the learner is being asked: ``"maintenance"``, ``"cycle"`` (or ``"unknown"``
        while ``mode = "auto"`` has not seen enough calls)."""
        if self.mode != "auto":
            return self.mode
        return self._detected or "unknown"

    def _asked_every_cycle(self) -> bool:
        if self.mode != "auto":
            return self.mode == "cycle"
        if self._detected is None:
            # Asked in two consecutive cycles: a "cycle" decision point. A "maintenance" one
            # is asked so only when control passes from one maintenance behavior to another.
            gap = self._observed - self._last_ask
            self._last_ask = self._observed
            if gap == 1:
                self._streak += 1
                if self._last_kind is not _MAINTENANCE or self._streak >= 3:
                    self._detected = "cycle"
            else:
                self._streak = 0
        return self._detected == "cycle"

    def _choose_every_cycle(self) -> str:
        if self._due and self._task is not None:
            self._due = False
            node = self._node
            option = self._recommend(node)
            self._visit = [node, self.last_criterion, self.last_values[1][1], False]
            return option
        option = self.reconsider()
        if option is not None:
            return option
        self.last_criterion = ""
        self.last_values = ()
        return OBSERVE
