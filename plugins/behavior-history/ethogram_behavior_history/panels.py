"""What ``ethogram view`` shows of a behavior-history learner (the ``ethogram_view_panels`` hook).

From every checkpoint of a run (``checkpoints/seed-<s>-trial-<k>.json``) this makes, per seed,
robot, learner and task:

* a **tree** panel: the history tree at each checkpoint, in the list notation of P2 Fig. 1
  folded at its junctions — a node of the page is a *segment* (the nodes up to a junction, as
  ``(S 5) (A 5)``), its children the branches that leave it — with E(eval) (Relation 2) where
  the segment ends, so one can watch the tree grow and be pruned checkpoint by checkpoint;
* a **series** panel per task: nodes in the tree per task trial (P2 Figs. 10, 12, 16) and
  E(eval) at the first junction (Fig. 11), one line per robot, from the last checkpoint's log.

Segments rather than single nodes: a trial's path is tens of nodes long and nests only where
paths part, so one level per node would bury the junctions, which are what the paper reads.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ethogram.runner import rundir

from ethogram_behavior_history._learner import TASK_NAMES, BehaviorHistory
from ethogram_behavior_history._tree import HistoryTree, Node, expectations_at, format_number
from ethogram_behavior_history.figures import history_states, learner_from_state, learners_in

__all__ = ["tree_roots", "run_panels"]

_CHECKPOINT = re.compile(r"seed-(-?\d+)-trial-(\d+)\.json$")


def _node_text(node: Node) -> str:
    if node.is_end:
        trial = f" @{node.trial}" if node.trial is not None else ""
        return f"(E {node.n} {format_number(round(node.performance, 1))}{trial})"
    return f"({node.symbol} {node.n})"


def tree_roots(tree: HistoryTree) -> list[dict[str, Any]]:
    """The tree as the page's nested segments (empty tree: no roots)."""
    if tree.root is None:
        return []
    stack: list[tuple[Node, list[dict[str, Any]]]] = [(tree.root, [])]
    roots = stack[0][1]
    while stack:  # iterative: a deep tree must not hit the recursion limit
        first, siblings = stack.pop()
        parts = [_node_text(first)]
        node = first
        while len(node.children) == 1:
            node = next(iter(node.children.values()))
            parts.append(_node_text(node))
        made = {"label": " ".join(parts), "children": []}
        if not node.is_end and node.children:
            e = expectations_at(node)
            made["detail"] = (f"E(eval) {e.total:.1f}; E_i " + ", ".join(
                f"{s} {v:.1f}" for s, v in e.by_symbol.items()))
        siblings.append(made)
        for child in reversed(list(node.children.values())):
            stack.append((child, made["children"]))
    return roots


def _checkpoints(run_dir: Path) -> list[tuple[int, int, Path]]:
    found = []
    for path in Path(run_dir, "checkpoints").glob("seed-*-trial-*.json"):
        match = _CHECKPOINT.search(path.name)
        if match:
            found.append((int(match.group(1)), int(match.group(2)), path))
    return sorted(found)


def _series(logs: Mapping[str, list[Mapping[str, Any]]], task: str) -> list[dict[str, Any]]:
    name = TASK_NAMES.get(task, task)
    nodes = {"kind": "series", "title": f"Nodes in the {name} tree per trial of the task",
             "note": "P2 Figs. 10, 12, 16; a task trial is one search (or homing) of a run "
                     "trial, so a run has more task trials than trials",
             "x": f"{name.lower()} task trial", "y": "nodes", "lines": []}
    junction = {"kind": "series", "title": f"E(eval) at the first junction, {name} task",
                "note": "P2 Fig. 11: the expected performance (%) where the stored paths "
                        "first part; gaps where the tree had no junction yet",
                "x": f"{name.lower()} task trial", "y": "E(eval) %", "lines": []}
    for label, records in logs.items():
        x = [r["trial"] for r in records]
        nodes["lines"].append({"label": label, "x": x, "y": [r["nodes"] for r in records]})
        junction["lines"].append({"label": label, "x": x, "y": [
            None if r["junction"] is None else round(float(r["E"]), 3) for r in records]})
    return [nodes, junction]


def run_panels(run_dir: str | Path, metadata: Mapping[str, Any] | None = None
               ) -> list[dict[str, Any]] | None:
    """The panels of every behavior-history learner in a run (``None``: there is none)."""
    versions: dict[tuple[int, str, str, str], list[dict[str, Any]]] = {}
    last: dict[str, BehaviorHistory] = {}
    for seed, trial, path in _checkpoints(Path(run_dir)):
        data = rundir.read_json(path)
        with rundir.damaged(path):
            for (_seed, agent, name), state in history_states(data, seed):
                learner = learner_from_state(state)
                for task, tree in learner.trees.items():
                    versions.setdefault((seed, agent, name, task), []).append({
                        "label": f"after trial {trial}: {tree.node_count()} nodes, "
                                 f"{tree.paths} paths",
                        "roots": tree_roots(tree)})
    if not versions:
        return None
    # the series need each learner's trial log, which lives in learners.jsonl (the state
    # stays bounded): the learners of each seed's last checkpoint with their records
    for (seed, agent, _name), learner in learners_in(run_dir).items():
        last[f"seed {seed} {agent}"] = learner
    panels: list[dict[str, Any]] = []
    for (seed, agent, name, task), items in versions.items():
        panels.append({
            "kind": "tree", "versions": items,
            "title": f"{TASK_NAMES.get(task, task)} task tree: seed {seed}, {agent}, {name}",
            "note": "P2's list notation (Fig. 1), folded at each junction: (symbol n) per "
                    "node, (E n eval @trial) per end node; E(eval) and E_i per option where "
                    "paths part (Relations 2, 3). The slider walks the checkpoints."})
    tasks = list(dict.fromkeys(t for lr in last.values() for t in lr.trees))
    for task in tasks:
        panels += _series({label: lr.trial_log(task) for label, lr in last.items()
                           if task in lr.trees}, task)
    return panels
