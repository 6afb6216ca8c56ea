"""Figures and reports of what a behavior-history learner learned, in the manner of P2 §4.

From the learner's own state (its per-trial log, trees, GOT and choice trace) this draws:

* nodes in the tree per trial of a task (Figs. 10, 12 and 16), with an optional dashed line
  where the conditions changed (the switch of configuration (d));
* E(eval) at the first junction per trial (Fig. 11), and for a single run E_i(eval) per option;

and writes a text report per learner: each tree in list notation (Figs. 1, 9, 14), E_i at the
first junction, the GOT (Tables 1, 2) and the choice trace of the first and last 20 trials
(Fig. 15).

:func:`run_figures` is what the ``ethogram_figures`` hook calls for ``ethogram plot RUN_DIR``:
it reads the last checkpoint of each seed (``checkpoints/seed-<s>-trial-<k>.json``, holding
``{"learners": {agent: {learner name: state}}}``), recognises this plugin's states by their
layout, and puts back each learner's choice trace and per-trial log from the run's
``learners.jsonl`` (they are not part of the state, which stays bounded; see
:meth:`BehaviorHistory.records`), up to that checkpoint's trial. Matplotlib is used through its object API (no pyplot, no display).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ethogram.errors import UserError

from ethogram_behavior_history._learner import (
    READABLE_FORMATS,
    TASK_NAMES,
    BehaviorHistory,
    upgrade_state,
)

__all__ = [
    "is_history_state",
    "learner_from_state",
    "plot_nodes",
    "plot_first_junction",
    "report",
    "run_figures",
    "latest_checkpoints",
    "learners_in",
    "history_states",
]

_CHECKPOINT = re.compile(r"seed-(-?\d+)-trial-(\d+)\.json$")


def is_history_state(state: Any) -> bool:
    """Whether ``state`` is a :class:`BehaviorHistory` ``state_dict``."""
    state = upgrade_state(state)
    return (isinstance(state, Mapping) and state.get("format") in READABLE_FORMATS
            and {"trees", "got", "unsent", "episode"} <= set(state))


def learner_from_state(state: Mapping[str, Any], options: Sequence[str] | None = None,
                       records: Sequence[Mapping[str, Any]] = ()) -> BehaviorHistory:
    """A learner restored from ``state`` and the ``records`` it handed out before it
    (options: those seen in its choices and GOT)."""
    learner = BehaviorHistory()
    state = upgrade_state(state)
    if options is None:
        seen = {r["choice"][3] for r in [*records, *state["unsent"]] if "choice" in r}
        for table in state["got"].values():
            seen.update(table)
        seen.update(state["symbols"].values())
        options = ["observe"] + sorted(seen - {"observe"})
    learner.bind(options)
    learner.load_state_dict(state)
    # the state's own records (load_state_dict replayed them) come after those handed out
    unsent = learner.records()
    learner.choices, learner.log = [], {}
    learner.replay_records(records)
    learner.replay_records(unsent)
    return learner


def _records(run_dir: Path, upto: dict[int, int]) -> dict[tuple[int, str, str], list[dict]]:
    """Each learner's records in ``learners.jsonl``, by (seed, agent, learner), up to the trial
    of its seed's last checkpoint."""
    from ethogram.runner import rundir

    path = run_dir / rundir.LEARNERS
    found: dict[tuple[int, str, str], list[dict]] = {}
    for number, line in enumerate(rundir.read_jsonl(path), 1):
        seed, trial = line.get("seed"), line.get("trial", 0)
        if not (isinstance(seed, int) and isinstance(trial, int)):
            raise UserError(f"{path}:{number}: 'seed' and 'trial' must be integers; the run "
                            f"directory is damaged, run the experiment again")
        if seed in upto and trial <= upto[seed]:
            key = (seed, str(line.get("agent")), str(line.get("learner")))
            record = line.get("record")
            if not _is_record(record):
                raise UserError(f"{path}:{number}: not a behavior-history record (a choice of "
                                f"8 values, or a task's trial log); the run directory is "
                                f"damaged, run the experiment again")
            found.setdefault(key, []).append(record)
    return found


def _is_record(record: Any) -> bool:
    """Whether ``record`` has the layout of one of :meth:`BehaviorHistory.records`."""
    if not isinstance(record, Mapping):
        return False
    if "choice" in record:
        return isinstance(record["choice"], list) and len(record["choice"]) == 8
    return isinstance(record.get("task"), str) and isinstance(record.get("trial_log"), Mapping)


def _figure(width: float = 6.4, height: float = 3.6):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout(rect=(0, 0.04 if fig.texts else 0, 1, 1))
    fig.savefig(path)
    return path


def _task_trials(ax, logs: Mapping[str, Sequence[Mapping[str, Any]]], task: str) -> None:
    """Label the x-axis as the task's own trials and say in the figure how they relate to the
    run's trials: the learner counts a trial per uninterrupted period of a task (README,
    "Deviations and choices", 2), so a run trial in which the robot lost the block twice
    holds three trials of the searching task."""
    name = TASK_NAMES.get(task, task).lower()
    ax.set_xlabel(f"task trial (one period of the {name} task; a run trial may hold several)")
    counts = [(len(records), len({r["run_trial"] for r in records}))
              for records in logs.values() if records]
    if counts:
        most = max(counts)
        ax.figure.text(0.01, 0.01, f"task trials, not run trials: {most[0]} {name} task trials "
                                   f"in {most[1]} run trials" +
                       (" (the run with the most)" if len(counts) > 1 else ""),
                       fontsize="x-small", color="0.35")


def _switch_lines(ax, switch: float | Mapping[str, float | None] | None) -> None:
    """A dashed line where the conditions changed; per label (in its line's colour) when the
    change fell on a different trial of the task for each run."""
    if switch is None:
        return
    if not isinstance(switch, Mapping):
        ax.axvline(switch, color="0.4", linestyle="--", linewidth=1)
        return
    colours = {line.get_label(): line.get_color() for line in ax.get_lines()}
    for label, x in switch.items():
        if x is not None:
            ax.axvline(x, color=colours.get(label, "0.4"), linestyle="--", linewidth=0.9)


def plot_nodes(logs: Mapping[str, Sequence[Mapping[str, Any]]], path: str | Path, *,
               task: str = "S", switch: float | Mapping[str, float | None] | None = None,
               title: str | None = None) -> Path:
    """Nodes in the tree of ``task`` per trial, one line per label (Figs. 10, 12, 16)."""
    fig = _figure()
    ax = fig.add_subplot()
    for label, records in logs.items():
        if records:
            ax.plot([r["trial"] for r in records], [r["nodes"] for r in records],
                    label=label, linewidth=1.2)
    _switch_lines(ax, switch)
    _task_trials(ax, logs, task)
    ax.set_ylabel("Number of nodes")
    ax.set_title(title or f"Number of nodes in the tree - {TASK_NAMES.get(task, task)} Task")
    ax.set_ylim(bottom=0)
    if 1 < len(logs) <= 12:
        ax.legend(fontsize=7)
    return _save(fig, Path(path))


def plot_first_junction(logs: Mapping[str, Sequence[Mapping[str, Any]]], path: str | Path, *,
                        task: str = "S",
                        switch: float | Mapping[str, float | None] | None = None,
                        title: str | None = None) -> Path:
    """E(eval) at the first junction per trial (Fig. 11); one run also gets E_i per option.

    Trials whose tree had no first junction (see :meth:`BehaviorHistory.first_junction`) are
    gaps, not zeros.
    """
    fig = _figure()
    ax = fig.add_subplot()
    for label, records in logs.items():
        if records:
            # no junction yet (or the most used path has no maintenance node): a gap
            ax.plot([r["trial"] for r in records],
                    [np.nan if r["junction"] is None else r["E"] for r in records],
                    label=label, linewidth=1.4 if len(logs) == 1 else 1.0)
    if len(logs) == 1:
        records = next(iter(logs.values()))
        options = list(dict.fromkeys(o for r in records for o in r["E_i"]))
        for option in options:
            ax.plot([r["trial"] for r in records],
                    [r["E_i"].get(option, np.nan) for r in records],
                    linestyle=":", linewidth=1, label=f"E_i {option}")
    _switch_lines(ax, switch)
    _task_trials(ax, logs, task)
    ax.set_ylabel("%")
    ax.set_ylim(0, 100)
    ax.set_title(title or f"E(eval) at the first junction - {TASK_NAMES.get(task, task)} Task")
    if len(logs) <= 12:
        ax.legend(fontsize=7)
    return _save(fig, Path(path))


def report(learner: BehaviorHistory, *, title: str = "", trace_trials: int = 20) -> str:
    """Trees in list notation, first junctions, GOTs and the choice trace of the first and last
    ``trace_trials`` trials of each task (Fig. 15)."""
    lines = [f"# {title}" if title else "# behavior history", ""]
    lines.append(learner.describe())
    for task in learner.trees:
        trials = sorted({c.trial for c in learner.choice_trace(task)})
        if not trials:
            continue
        chosen = set(trials[:trace_trials]) | set(trials[-trace_trials:])
        lines += ["", f"choices, {TASK_NAMES.get(task, task)} task (trial option criterion "
                      f"eval(t) E(eval)); first and last {trace_trials} trials, without the "
                      f"default Observe of new paths:",
                  learner.format_choices(task, sorted(chosen), per_line=5, defaults=False)]
    return "\n".join(lines) + "\n"


def latest_checkpoints(run_dir: str | Path) -> dict[int, Path]:
    """The last checkpoint file of each seed of a run directory."""
    found: dict[int, tuple[int, Path]] = {}
    for path in sorted(Path(run_dir, "checkpoints").glob("seed-*-trial-*.json")):
        match = _CHECKPOINT.search(path.name)
        if match is None:
            continue
        seed, trial = int(match.group(1)), int(match.group(2))
        if seed not in found or trial > found[seed][0]:
            found[seed] = (trial, path)
    return {seed: path for seed, (_t, path) in sorted(found.items())}


def task_trial_at(records: Sequence[Mapping[str, Any]], run_trial: int) -> float | None:
    """The trial number of a task at which the run's trial ``run_trial`` began (for drawing a
    schedule change on a per-task axis); ``None`` if the log never got there."""
    for record in records:
        if record["run_trial"] >= run_trial:
            return record["trial"] - 0.5
    return None


def learners_in(run_dir: str | Path) -> dict[tuple[int, str, str], BehaviorHistory]:
    """``(seed, agent, learner name) -> learner`` restored from each seed's last checkpoint,
    with its choice trace and trial log put back from ``learners.jsonl``."""
    from ethogram.runner import rundir

    states: dict[tuple[int, str, str], Mapping[str, Any]] = {}
    files: dict[tuple[int, str, str], Path] = {}
    upto: dict[int, int] = {}
    for seed, path in latest_checkpoints(run_dir).items():
        data = rundir.read_json(path)
        with rundir.damaged(path):
            upto[seed] = int(data.get("trial", 0))
            for key, state in history_states(data, seed):
                states[key], files[key] = state, path
    records = _records(Path(run_dir), upto) if states else {}
    found = {}
    for key, state in states.items():
        with rundir.damaged(files[key]):  # the records were checked: the state is at fault
            found[key] = learner_from_state(state, records=records.get(key, ()))
    return found


def history_states(checkpoint: Mapping[str, Any], seed: int
                   ) -> list[tuple[tuple[int, str, str], Mapping[str, Any]]]:
    """``((seed, agent, learner name), state)`` of each behavior-history learner in a
    checkpoint's data (``{"learners": {agent: {name: state}}}``)."""
    learners = checkpoint.get("learners") or {}
    if not isinstance(learners, Mapping) or not all(
            isinstance(v, Mapping) for v in learners.values()):
        raise ValueError("'learners' must be a table of learner states per agent")
    return [((seed, agent, name), state) for agent, states in sorted(learners.items())
            for name, state in states.items() if is_history_state(state)]


def run_figures(run_dir: str | Path, out_dir: str | Path,
                metadata: Mapping[str, Any] | None = None) -> list[Path] | None:
    """Figures of every behavior-history learner in a run directory (``None``: there is none).

    A schedule change recorded in ``metadata`` (the first one) is drawn as a dashed line.
    """
    found = learners_in(run_dir)
    if not found:
        return None
    out = Path(out_dir)
    written = []
    learners = {f"seed {seed} {agent} {name}": learner
                for (seed, agent, name), learner in found.items()}
    tasks = list(dict.fromkeys(t for lr in learners.values() for t in lr.trees))
    changes = [int(c["trial"]) for c in (metadata or {}).get("schedule", []) if "trial" in c]
    for task in tasks:
        logs = {label: lr.trial_log(task) for label, lr in learners.items()}
        switch = ({label: task_trial_at(records, changes[0]) for label, records in logs.items()}
                  if changes else None)
        stem = f"behavior-history-{TASK_NAMES.get(task, task).lower()}"
        written.append(plot_nodes(logs, out / f"{stem}-nodes.png", task=task, switch=switch))
        written.append(plot_first_junction(logs, out / f"{stem}-first-junction.png", task=task,
                                           switch=switch))
    text = "\n".join(report(lr, title=label) for label, lr in learners.items())
    path = out / "behavior-history-report.txt"
    path.write_text(text, encoding="utf-8")
    written.append(path)
    return written
