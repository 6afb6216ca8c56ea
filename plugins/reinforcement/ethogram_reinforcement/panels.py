"""What ``ethogram view`` shows of this plugin's learners (the ``ethogram_view_panels`` hook).

The learned structure of a tabular learner is its table, so each is shown as a *heat map*:
one row per state the learner has met, one column per option, the action value in each cell
(red above zero, blue below), the greedy action of each state outlined — P3 Fig. 1's policy
``f(x) = argmax_a Q(x, a)`` — and a slider over the run's checkpoints, so one watches the
table grow and its values settle (a cell's tooltip gives its change since the previous
checkpoint). Per learner:

* ``q_learning``, ``monolithic_q``, ``lbw_q`` (P3 §3.2, §4.1, §5): the Q table;
  ``lec_q`` (§5) also the critic's bias table B;
* ``lion`` (§3.4-3.7): the overt table Q and the perceptual table Qp;
* ``modular_q``, and the ``q_merging`` arbiter's learner (§4.3-4.5): one table per module
  (goal); ``hybrid_q`` (§4.7) also the monolithic table;
* ``statistical_planner`` (§2): per event type and option the successes over tries, the cell
  coloured by the success rate, the option with the best rate outlined.

A series panel counts the states of every table at each checkpoint. States are labelled with
the learner's ``state`` features from the run's resolved parameters (``sonar:min in [0.4,
1)``); without them (a learner of a third party's robot spec, a run recorded without the
parameters) with the raw tuple. Only plain data is read: no scene, no learner is built.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = ["run_panels", "state_label", "MAX_ROWS", "MAX_TABLES"]

_CHECKPOINT = re.compile(r"seed-(-?\d+)-trial-(\d+)\.json$")
#: the learner types of this plugin whose tables are Q tables (``q``)
_Q_TYPES = ("q_learning", "monolithic_q", "lec_q", "lbw_q")
#: rows of a heat map at most (a grid world's table can have thousands of states): the states
#: met first (the tables keep insertion order), the rest counted in the note
MAX_ROWS = 120
#: heat maps at most (a swarm of Q learners): the first robots', the rest counted in a note
MAX_TABLES = 12


def _fmt(x: float) -> str:
    return f"{x:g}"


def state_label(state: Any, features: Sequence[Any] | None) -> str:
    """A discretised state as a person reads it: ``key=level`` or ``key in [lo, hi)`` per
    feature, given the learner's ``state`` parameter (``(key, edges)`` pairs)."""
    if not isinstance(state, list) or not features or len(state) != len(features):
        return json.dumps(state) if not isinstance(state, str) else state
    parts = []
    for level, feature in zip(state, features, strict=True):
        key, edges = (feature.get("key"), feature.get("edges", [])) if isinstance(
            feature, Mapping) else feature
        if not edges or not isinstance(level, int):
            parts.append(f"{key}={level}")
        elif level == 0:
            parts.append(f"{key}<{_fmt(edges[0])}")
        elif level >= len(edges):
            parts.append(f"{key}>={_fmt(edges[-1])}")
        else:
            parts.append(f"{key} in [{_fmt(edges[level - 1])}, {_fmt(edges[level])})")
    return " ".join(parts)


def _goal_label(state: Any, features: Sequence[Any] | None, goals: Sequence[str]) -> str:
    """A monolithic state ``[world, goal bits]`` (P3 §4.1)."""
    if isinstance(state, list) and len(state) == 2 and isinstance(state[1], list):
        active = [g for g, bit in zip(goals, state[1], strict=False) if bit] if goals else \
            [str(state[1])]
        return f"{state_label(state[0], features)} | goals: {', '.join(active) or 'none'}"
    return state_label(state, features)


class _Tables:
    """The heat maps being gathered: per table key, its versions (one per checkpoint)."""

    def __init__(self) -> None:
        self.versions: dict[tuple[str, str], list[dict[str, Any]]] = {}
        self.sizes: dict[str, dict[str, list[int]]] = {}

    def add_q(self, key: tuple[str, str], label: str, table: Sequence[Any],
              columns: Sequence[str], name_of: Any, trial: int) -> None:
        rows = [(name_of(state), [float(v) for v in values]) for state, values in table]
        marks = []
        for i, (_name, values) in enumerate(rows[:MAX_ROWS]):
            if values and min(values) < max(values):  # all equal: no preference to mark
                best = max(values)
                marks += [[i, j] for j, v in enumerate(values) if v == best]
        self._add(key, label, rows, list(columns), marks, None, trial)

    def add_counts(self, key: tuple[str, str], label: str, counts: Sequence[Any],
                   name_of: Any, trial: int) -> None:
        options: list[str] = []
        cells: dict[str, dict[str, tuple[int, int]]] = {}
        for event_type, option, n, successes in counts:
            if option not in options:
                options.append(option)
            cells.setdefault(name_of(event_type), {})[option] = (int(n), int(successes))
        rows, text, marks = [], [], []
        for i, (name, by_option) in enumerate(cells.items()):
            rates = [by_option[o][1] / by_option[o][0] if by_option.get(o, (0, 0))[0] else None
                     for o in options]
            rows.append((name, rates))
            text.append([f"{by_option[o][1]}/{by_option[o][0]}" if o in by_option else ""
                         for o in options])
            known = [r for r in rates if r is not None]
            if known and i < MAX_ROWS:
                marks += [[i, j] for j, r in enumerate(rates) if r == max(known)]
        self._add(key, label, rows, options, marks, text, trial)

    def _add(self, key: tuple[str, str], label: str, rows: list[tuple[str, list[Any]]],
             columns: list[str], marks: list[list[int]], text: list[list[str]] | None,
             trial: int) -> None:
        version = {"label": f"{label}: {len(rows)} states", "columns": columns,
                   "rows": [name for name, _v in rows[:MAX_ROWS]],
                   "values": [values for _n, values in rows[:MAX_ROWS]], "marks": marks}
        if text is not None:
            version["text"] = text[:MAX_ROWS]
        if len(rows) > MAX_ROWS:
            version["label"] += f" (the first {MAX_ROWS} met shown)"
        self.versions.setdefault(key, []).append(version)
        line = self.sizes.setdefault(" ".join(key), {"x": [], "y": []})
        line["x"].append(trial)
        line["y"].append(len(rows))


def _learner_params(metadata: Mapping[str, Any], agent: str) -> dict[str, dict[str, Any]]:
    """The resolved parameters of ``agent``'s learners, by learner name, with ``type``; a
    ``q_merging`` arbiter's learner under its ``learner_name``."""
    groups = ((metadata.get("resolved") or {}).get("robots") or {})
    group = next((g for g in groups if agent == g or re.fullmatch(rf"{re.escape(g)}_\d+", agent)),
                 None)
    if group is None:
        return {}
    robot = groups[group] or {}
    found = {name: dict(p) for name, p in (robot.get("learners") or {}).items()
             if isinstance(p, Mapping)}
    arbiter = robot.get("arbiter") or {}
    if arbiter.get("type") == "q_merging":
        found[arbiter.get("learner_name", "q_merging")] = {
            **arbiter, "type": "hybrid_q" if arbiter.get("hybrid") else "modular_q"}
    return found


def _kind(state: Mapping[str, Any], params: Mapping[str, Any]) -> str | None:
    """Which of this plugin's learners ``state`` is (``None``: not one of ours)."""
    kind = params.get("type")
    if kind in (*_Q_TYPES, "lion", "modular_q", "hybrid_q", "statistical_planner"):
        return kind
    if not params:  # no resolved parameters: recognise the state's own keys
        if "counts" in state and "monitored" in state:
            return "statistical_planner"
        if "modules" in state:
            return "hybrid_q" if "mono" in state else "modular_q"
        if "qp" in state:
            return "lion"
        if "q" in state and "options" in state:
            return "q_learning"
    return None


def _gather(tables: _Tables, where: str, label: str, kind: str, state: Mapping[str, Any],
            params: Mapping[str, Any], trial: int) -> None:
    features = params.get("state")
    goals = list(params.get("goals") or [])
    options = list(state.get("options") or params.get("options") or [])

    def name_of(s: Any) -> str:
        return state_label(s, features)

    if kind == "statistical_planner":
        tables.add_counts((where, "counts"), label, state["counts"], name_of, trial)
        return
    if kind == "lion":
        tables.add_q((where, "Q (overt)"), label, state["q"],
                     state.get("overt_options") or options, name_of, trial)
        tables.add_q((where, "Qp (perceptual)"), label, state["qp"],
                     state.get("perceptual_options") or [], name_of, trial)
        return
    if kind in ("modular_q", "hybrid_q"):
        for i, module in enumerate(state["modules"]):
            goal = goals[i] if i < len(goals) else str(i)
            tables.add_q((where, f"module {goal}"), label, module, options, name_of, trial)
        if kind == "hybrid_q" and "mono" in state:
            mono = [[[s, g], row] for s, g, row in state["mono"]]
            tables.add_q((where, "monolithic Q"), label, mono, options,
                         lambda s: _goal_label(s, features, goals), trial)
        return
    if kind == "monolithic_q":
        tables.add_q((where, "Q"), label, state["q"], options,
                     lambda s: _goal_label(s, features, goals), trial)
    else:
        tables.add_q((where, "Q"), label, state["q"], options, name_of, trial)
    if kind == "lec_q" and "bias" in state:
        tables.add_q((where, "critic bias B"), label, state["bias"], options, name_of, trial)


def run_panels(run_dir: str | Path, metadata: Mapping[str, Any] | None = None
               ) -> list[dict[str, Any]] | None:
    """The panels of every learner of this plugin in a run (``None``: there is none)."""
    metadata = metadata or {}
    found = []
    for path in Path(run_dir, "checkpoints").glob("seed-*-trial-*.json"):
        match = _CHECKPOINT.search(path.name)
        if match:
            found.append((int(match.group(1)), int(match.group(2)), path))
    tables = _Tables()
    learners_seen: list[str] = []
    for seed, trial, path in sorted(found):
        data = json.loads(path.read_text(encoding="utf-8"))
        for agent, learners in (data.get("learners") or {}).items():
            params_of = _learner_params(metadata, agent)
            for name, state in (learners or {}).items():
                if not isinstance(state, Mapping):
                    continue
                params = params_of.get(name, {})
                kind = _kind(state, params)
                if kind is None:
                    continue
                where = f"seed {seed} {agent} {name}"
                if where not in learners_seen:
                    learners_seen.append(where)
                if learners_seen.index(where) >= MAX_TABLES:
                    continue
                _gather(tables, where, f"seed {seed}, trial {trial}", kind, state, params,
                        trial)
    if not tables.versions:
        return None
    panels: list[dict[str, Any]] = []
    for (where, table), versions in tables.versions.items():
        what = ("successes / tries per event type and option; outlined: the best success rate"
                if table == "counts" else
                "action value per state (rows, in the order met) and option; outlined: the "
                "greedy action (P3 Fig. 1), none where all values are equal")
        panels.append({"kind": "heatmap", "title": f"{table} of {where}",
                       "note": f"{what}; the slider walks the checkpoints", "corner": "state",
                       "versions": versions})
    note = "states in each table at each checkpoint"
    if len(learners_seen) > MAX_TABLES:
        note += (f"; {len(learners_seen) - MAX_TABLES} more learners not shown (the first "
                 f"{MAX_TABLES} are)")
    panels.append({"kind": "series", "title": "States in the tables", "note": note,
                   "x": "trial (checkpoint)", "y": "states",
                   "lines": [{"label": k, **v} for k, v in tables.sizes.items()]})
    return panels
