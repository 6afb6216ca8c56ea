"""What ``ethogram view`` shows of perceptive-graph agents (the ``ethogram_view_panels`` hook).

From every checkpoint of a run, per seed, robot and agent (task) of the hierarchy: the nodes
of its perceptive graph (as P1 §3.3 counts them: every ``N_P``, every ``N_B`` and ``P_err``)
and the constraint failures blamed on it (P1 §1.2, §2.3), checkpoint by checkpoint — the two
numbers P1's Fig. 9 and its learning criterion read — and a table of the last checkpoint's
graphs (perceptive and choice nodes, arcs, arcs to ``P_err``, losing nodes, decisions).

Only the checkpoints' plain data is read (:meth:`PerceptiveGraph.from_data`): no scene and no
learner parameters are needed to show a run.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ethogram.runner import rundir

from ethogram_perceptive_graph.graph import PerceptiveGraph
from ethogram_perceptive_graph.learner import STATE_FORMAT

__all__ = ["run_panels"]

_CHECKPOINT = re.compile(r"seed-(-?\d+)-trial-(\d+)\.json$")
_COLUMNS = ("agent", "perceptive_nodes", "choice_nodes", "nodes", "arcs", "failure_arcs",
            "losing_choice_nodes", "failures", "decisions")


def _summary(state: Mapping[str, Any]) -> dict[str, int]:
    out = PerceptiveGraph.from_data(state["graph"]).summary()
    out["failures"] = int(state["failures"])
    out["decisions"] = int(state["decisions"])
    return out


def run_panels(run_dir: str | Path, metadata: Mapping[str, Any] | None = None
               ) -> list[dict[str, Any]] | None:
    """The panels of every perceptive-graph agent in a run (``None``: there is none)."""
    found = []
    for path in Path(run_dir, "checkpoints").glob("seed-*-trial-*.json"):
        match = _CHECKPOINT.search(path.name)
        if match:
            found.append((int(match.group(1)), int(match.group(2)), path))
    series: dict[str, dict[str, list[int]]] = {}
    last: dict[str, dict[str, int]] = {}
    for seed, trial, path in sorted(found):
        data = rundir.read_json(path)
        with rundir.damaged(path):  # a damaged checkpoint is one line naming it
            for robot, learners in (data.get("learners") or {}).items():
                for name, state in (learners or {}).items():
                    if not (isinstance(state, Mapping) and state.get("format") == STATE_FORMAT):
                        continue
                    label = f"seed {seed} {robot} {name}"
                    s = _summary(state)
                    line = series.setdefault(label, {"trial": [], "nodes": [], "failures": []})
                    line["trial"].append(trial)
                    line["nodes"].append(s["nodes"])
                    line["failures"].append(s["failures"])
                    last[label] = s
    if not series:
        return None

    def lines(key: str) -> list[dict[str, Any]]:
        return [{"label": label, "x": v["trial"], "y": v[key]} for label, v in series.items()]

    return [
        {"kind": "series", "title": "Perceptive graph nodes per agent",
         "note": "P1 §3.3's count (every N_P, every N_B and P_err) at each checkpoint",
         "x": "trial (checkpoint)", "y": "nodes", "lines": lines("nodes")},
        {"kind": "series", "title": "Constraint failures blamed on each agent",
         "note": "cumulative since the run's start: the deepest agent on the path whose "
                 "constraint broke is blamed (P1 §1.2, §2.3)",
         "x": "trial (checkpoint)", "y": "failures", "lines": lines("failures")},
        {"kind": "table", "title": "Perceptive graphs at the last checkpoint",
         "columns": list(_COLUMNS),
         "rows": [[label, *(s[c] for c in _COLUMNS[1:])] for label, s in last.items()]},
    ]
