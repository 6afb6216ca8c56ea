"""``ethogram view``: one self-contained HTML page to look at a run.

Behavior-based robotics is read through *who had control when*. The page shows, for a run
directory: playback of every recorded trial (the arena and robots drawn as vector shapes from
the snapshots), the ethogram (one ribbon per robot, coloured by the behavior in control, with
the learner choices and scene events marked on it, and for any cycle the active and suppressed
behaviors), the learning curves of the run's metrics, and the learned structures that learner
plugins contribute through the ``ethogram_view_panels`` hook.

**One file, no network.** The page is a single HTML file: the data as one JSON block, the
script and style inline, written for this page in plain JavaScript with canvas and SVG
(:mod:`ethogram.runner.viewpage`). No library is vendored: what the page draws — polygons,
ribbons, line charts, a tree of ``<details>`` — is a few hundred lines, against a charting
library of hundreds of kilobytes and a licence to carry. So it opens from a disk, a mail
attachment or a CI artifact, with no server.

**What the data is.** Everything comes from the run directory (:mod:`ethogram.runner.rundir`):
metrics for the curves, checkpoints for the panels, and, for each recorded trial, its
snapshot file, whose lines carry per cycle the scene snapshot and the controller trace (see
:mod:`ethogram.runner.tracelog`). The static arena comes from the scene, rebuilt from the
recorded parameters as ``ethogram replay`` does, through the scene's ``drawing()`` (see
:mod:`ethogram.scene`); poses are rounded to the millimetre and the milliradian, which keeps the
page small (the demo: see ``docs/view.md``).
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ethogram.errors import UnknownComponentError, UserError
from ethogram.runner import rundir
from ethogram.runner.experiment import make_scene

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["FORMAT", "PANEL_KINDS", "ViewCache", "run_data", "trial_data", "page_html",
           "write_view", "check_panel", "recorded_trials", "stamp"]

#: the version of the page's data layout (kept in the page, read by its script)
FORMAT = "ethogram-view/1"
#: the panel kinds a plugin may contribute, with the keys each needs (see the hook's contract)
PANEL_KINDS = {"tree": ("versions",), "heatmap": ("versions",), "series": ("lines",),
               "table": ("columns", "rows"), "text": ("text",)}
#: the page's script files, concatenated in this order (one scope)
SCRIPTS = ("util.js", "arena.js", "ribbons.js", "chart.js", "panels.js", "main.js")
_TRIAL_FILE = re.compile(r"trial-(\d+)\.jsonl$")
_SEED_DIR = re.compile(r"seed-(-?\d+)$")
_NOT_CURVES = ("sim_time",)


def recorded_trials(run_dir: Path, seeds: Sequence[int]) -> list[tuple[int, int, Path]]:
    """``(seed, trial, snapshot file)`` of every recorded trial, seeds in the run's order."""
    order = {s: i for i, s in enumerate(seeds)}
    found = []
    for folder in (run_dir / "snapshots").glob("seed-*"):
        match = _SEED_DIR.search(folder.name)
        if not match or not folder.is_dir():
            continue
        seed = int(match.group(1))
        for path in folder.glob("trial-*.jsonl"):
            t = _TRIAL_FILE.search(path.name)
            if t:
                found.append((seed, int(t.group(1)), path))
    return sorted(found, key=lambda f: (order.get(f[0], len(order)), f[0], f[1]))


def stamp(run_dir: str | Path) -> str:
    """A string that changes whenever a run directory gets a new trial or checkpoint."""
    run_dir = Path(run_dir)
    parts = []
    for name in (rundir.METRICS, rundir.EVENTS):
        path = run_dir / name
        parts.append(str(path.stat().st_size) if path.is_file() else "-")
    parts.append(str(sum(1 for _ in (run_dir / "snapshots").glob("seed-*/trial-*.jsonl"))))
    parts.append(str(sum(1 for _ in (run_dir / "checkpoints").glob("*.json"))))
    return ":".join(parts)


# --- one recorded trial -------------------------------------------------------------------------


def _r(value: Any, digits: int) -> float | None:
    value = float(value)
    return round(value, digits) if math.isfinite(value) else None


class _Scenes:
    """Scene drawings, one per (scene, parameters): a scene is built once for its layout."""

    def __init__(self, pm: PluginManager) -> None:
        self.pm = pm
        self._cache: dict[str, dict[str, Any] | None] = {}

    def drawing(self, header: Mapping[str, Any]) -> dict[str, Any] | None:
        key = json.dumps([header["scene"], header.get("kwargs")], sort_keys=True)
        if key not in self._cache:
            self._cache[key] = self._draw(header)
        return self._cache[key]

    def _draw(self, header: Mapping[str, Any]) -> dict[str, Any] | None:
        try:
            factory = self.pm.scenes.get(header["scene"])
        except UnknownComponentError as exc:
            raise UserError(f"view needs the scene that recorded the run: {exc}") from None
        env = make_scene(header["scene"], factory, header.get("kwargs") or {})
        try:
            if not hasattr(env, "drawing"):
                return None
            env.reset(seed=header["trial_seed"])
            return rundir.to_plain(env.drawing())
        finally:
            env.close()


def _read_lines(path: Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    lines = list(rundir.read_jsonl(path))
    if not lines or "scene" not in lines[0]:
        raise UserError(f"{path}: not a snapshot file of 'ethogram run' (no header line); "
                        f"record the trial again")
    header = lines[0]
    for key, kind in _HEADER.items():
        if key in header and not (isinstance(header[key], kind)
                                  and not isinstance(header[key], bool)):
            raise UserError(f"{path}:1: the header's {key!r} must be {kind.__name__}, got "
                            f"{header[key]!r:.40}; the snapshot file is damaged, record the "
                            f"trial again")
    return header, lines[1:]


#: types of what the page reads of a snapshot file's header
_HEADER = {"scene": str, "seed": int, "trial": int, "trial_seed": int, "agents": list,
           "kwargs": dict, "decisions": list, "actives": list}


def _trace_from_lines(header: Mapping[str, Any], lines: Sequence[Mapping[str, Any]],
                      agents: Sequence[str], cycles: int) -> dict[str, Any]:
    """Per agent and control cycle: the decision and active-set indices (-1: not alive), and
    the learner choices. Runs recorded before traces existed get the labels only."""
    control = {a: [-1] * cycles for a in agents}
    active = {a: [-1] * cycles for a in agents}
    choices: list[list[Any]] = []
    traced = "decisions" in header
    if traced:
        decisions = header["decisions"]
        actives = header["actives"]
        for line in lines:
            for agent, entries in (line.get("trace") or {}).items():
                start = line["cycle"] - len(entries)
                for k, entry in enumerate(entries):
                    c = start + k
                    if agent in control and 0 <= c < cycles:
                        control[agent][c], active[agent][c] = entry[0], entry[1]
                    if len(entry) > 2:
                        for learner, option, criterion, values in entry[2]:
                            choices.append([c, agent, learner, option, criterion, values])
    else:  # labels only: the behavior in control at each recorded cycle
        decisions, actives, index = [], [[]], {}
        previous = 0
        for line in lines:
            for agent, label in (line.get("labels") or {}).items():
                if agent not in control:
                    continue
                if label not in index:
                    index[label] = len(decisions)
                    decisions.append({"winner": label, "symbol": "", "kind": None,
                                      "suppressed": [], "path": []})
                for c in range(previous, min(line["cycle"], cycles)):
                    control[agent][c], active[agent][c] = index[label], 0
            previous = line["cycle"]
    return {"traced": traced, "decisions": decisions, "actives": actives,
            "control": control, "active": active, "choices": choices}


class ViewCache:
    """What a page's data is built from and does not change once written: the scenes'
    drawings and the recorded trials (a snapshot file is written whole, once). A served page
    keeps one, so that a rebuild after a new trial reads only what is new."""

    def __init__(self, pm: PluginManager) -> None:
        self.scenes = _Scenes(pm)
        self._trials: dict[tuple[Any, ...], dict[str, Any]] = {}

    def trial(self, path: Path, period: float, log: Sequence[Mapping[str, Any]],
              every: int | None = None) -> dict[str, Any]:
        info = path.stat()
        key = (str(path), info.st_mtime_ns, info.st_size, period, len(log), every)
        found = self._trials.get(key)
        if found is None:
            found = self._trials[key] = trial_data(path, self.scenes, period, log, every)
        return found


def trial_data(path: Path, scenes: _Scenes, period: float,
               log: Iterable[Mapping[str, Any]] = (), every: int | None = None
               ) -> dict[str, Any]:
    """What the page needs of one recorded trial (``log``: its lines of ``events.jsonl``,
    ``every``: the run's ``record.snapshot_every``).

    A snapshot file that a crash or a person damaged — a header without what it must hold,
    cycles that are not the runner's (not increasing, or further apart than ``every``), values
    of the wrong type — is one UserError naming it.
    """
    with rundir.damaged(path):
        header, lines = _read_lines(path)
        _check_cycles(path, lines, every)
        return _trial_data(header, lines, scenes, period, log)


#: the largest gap between recorded cycles when the run does not say (no ``record`` metadata)
MAX_SNAPSHOT_GAP = 10_000


def _check_cycles(path: Path, lines: Sequence[Mapping[str, Any]], every: int | None) -> None:
    gap = MAX_SNAPSHOT_GAP if every is None else every
    previous = 0
    for number, line in enumerate(lines, 2):
        cycle = line.get("cycle")
        first = number == 2  # cycle 0, the reset; then increasing, at most ``gap`` apart
        if isinstance(cycle, bool) or not isinstance(cycle, int) or not (
                previous + (0 if first else 1) <= cycle <= previous + gap):
            raise UserError(f"{path}:{number}: cycle {cycle!r} does not follow cycle {previous} "
                            f"(snapshots are {gap} cycle(s) apart); the snapshot file is "
                            f"damaged, record the trial again")
        previous = cycle


def _trial_data(header: Mapping[str, Any], lines: Sequence[Mapping[str, Any]], scenes: _Scenes,
                period: float, log: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    agents = list(header.get("agents") or [])
    for line in lines:
        for agent in (line.get("snapshot") or {}).get("robots", {}):
            if agent not in agents:
                agents.append(agent)
    cycles = max((int(line["cycle"]) for line in lines), default=0)
    poses: dict[str, list[float | None]] = {a: [] for a in agents}
    touching: dict[str, str] = {a: "" for a in agents}
    n_blocks = max((len((line.get("snapshot") or {}).get("blocks", ())) for line in lines),
                   default=0)
    blocks: list[list[float | None]] = [[] for _ in range(n_blocks)]
    for line in lines:
        snap = line.get("snapshot") or {}
        robots = snap.get("robots", {})
        touch = snap.get("touching", {})
        for agent in agents:
            pose = robots.get(agent)
            if pose is None:
                poses[agent] += [None, None, None]
            else:
                poses[agent] += [_r(pose[0], 3), _r(pose[1], 3), _r(pose[2], 3)]
            touching[agent] += "1" if touch.get(agent) else "0"
        placed = snap.get("blocks", ())
        for j in range(n_blocks):
            if j < len(placed):
                blocks[j] += [_r(placed[j][0], 3), _r(placed[j][1], 3), _r(placed[j][2], 3)]
            else:
                blocks[j] += [None, None, None]
    trace = _trace_from_lines(header, lines, agents, cycles)
    events, logged_choices = [], []
    for entry in log:
        if "event" in entry:
            events.append([entry["cycle"], entry.get("agent"), entry["event"]])
        elif "learner" in entry:
            logged_choices.append([entry["cycle"], entry["agent"], entry["learner"],
                                   entry["option"], entry.get("criterion", ""), {}])
    if not trace["traced"]:
        trace["choices"] = logged_choices
    return {
        "seed": header["seed"], "trial": header["trial"], "trial_seed": header["trial_seed"],
        "scene": header["scene"], "period": period, "agents": agents, "cycles": cycles,
        "frames": [int(line["cycle"]) for line in lines],
        # the labels only where no trace says who had control (runs recorded before traces)
        "labels": [] if trace["traced"] else [line.get("labels") or {} for line in lines],
        "poses": poses, "touching": touching, "blocks": blocks,
        "layout": scenes.drawing(header), "events": events, **trace,
    }


# --- the run ----------------------------------------------------------------------------------


def check_panel(panel: Any, plugin: str) -> dict[str, Any]:
    """``panel`` as plain data, or a UserError naming ``plugin`` and what is wrong."""
    where = f"plugin {plugin!r}: ethogram_view_panels returned"
    if not isinstance(panel, Mapping):
        raise UserError(f"{where} {type(panel).__name__} {panel!r:.60}, not a panel dict; see "
                        f"the hook reference (ethogram_view_panels)")
    kind = panel.get("kind")
    if kind not in PANEL_KINDS:
        raise UserError(f"{where} a panel of kind {kind!r}; kinds: {', '.join(PANEL_KINDS)}")
    missing = [k for k in ("title", *PANEL_KINDS[kind]) if k not in panel]
    if missing:
        raise UserError(f"{where} a {kind!r} panel without {', '.join(missing)}; see the hook "
                        f"reference (ethogram_view_panels)")
    try:
        return json.loads(rundir.dumps(panel))
    except (TypeError, ValueError) as exc:
        raise UserError(f"{where} panel {panel.get('title')!r} that is not plain data "
                        f"(JSON without NaN): {exc}") from None


def _panels(pm: PluginManager, run_dir: Path, metadata: Mapping[str, Any]) -> list[dict]:
    panels = []
    given = {"run_dir": run_dir, "metadata": metadata}
    for impl in reversed(pm.hook.ethogram_view_panels.get_hookimpls()):  # registration order
        with rundir.reading_hook(impl.plugin_name, "ethogram_view_panels", run_dir):
            result = impl.function(**{a: given[a] for a in impl.argnames})
        for panel in result or ():
            panels.append({**check_panel(panel, impl.plugin_name), "plugin": impl.plugin_name})
    return panels


def _curve_names(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    from ethogram.runner.plot import curve_metrics

    return curve_metrics(rows, skip=_NOT_CURVES)


#: what an entry of the event log that the page shows must hold, by its kind
_LOG_ENTRY = {"event": ("cycle", "agent", "event"),
              "learner": ("cycle", "agent", "learner", "option")}


def _trial_logs(path: Path, wanted: set[tuple[int, int]]
                ) -> dict[tuple[int, int], list[dict[str, Any]]]:
    """The event-log entries of each recorded trial in ``wanted``, checked for what the page
    reads of them."""
    logs: dict[tuple[int, int], list[dict[str, Any]]] = {k: [] for k in wanted}
    for number, entry in enumerate(rundir.read_jsonl(path), 1):
        key = (entry.get("seed"), entry.get("trial"))
        if not all(isinstance(k, int) and not isinstance(k, bool) for k in key):
            continue  # a schedule note, or no trial of a recorded one
        if key not in logs or "cycle" not in entry:
            continue
        kind = next((k for k in _LOG_ENTRY if k in entry), None)
        cycle = entry["cycle"]
        if kind is None or isinstance(cycle, bool) or not isinstance(cycle, int) or cycle < 0 \
                or not all(k in entry for k in _LOG_ENTRY[kind]):
            raise UserError(f"{path}:{number}: a cycle's entry must be an event with "
                            f"cycle, agent and event, or a choice with cycle, agent, learner "
                            f"and option; the event log is damaged, run the experiment again")
        logs[key].append(entry)
    return logs


def run_data(run_dir: str | Path, pm: PluginManager, *, live: bool = False,
             cache: ViewCache | None = None) -> dict[str, Any]:
    """Everything the page shows, as plain data (``cache``: kept between calls by a server)."""
    run_dir = Path(run_dir)
    metadata = rundir.read_metadata(run_dir)
    seeds = list(metadata.get("seeds", []))
    rows = rundir.read_metrics(run_dir / rundir.METRICS)
    names = _curve_names(rows) if rows else []
    recorded = recorded_trials(run_dir, seeds)
    logs = _trial_logs(run_dir / rundir.EVENTS, {(s, t) for s, t, _p in recorded})
    groups = (metadata.get("resolved") or {}).get("robots") or {}
    periods = [g.get("control_period") for g in groups.values() if g.get("control_period")]
    period = float(min(periods)) if periods else 0.1
    every = (metadata.get("record") or {}).get("snapshot_every")
    cache = cache if cache is not None else ViewCache(pm)
    spec = metadata.get("spec") or {}
    experiment = spec.get("experiment", spec) if isinstance(spec, Mapping) else {}
    return {
        "format": FORMAT,
        "live": live,
        "stamp": stamp(run_dir),
        "run": {"name": metadata.get("name", run_dir.name),
                "description": experiment.get("description", ""),
                "scene": (spec.get("scene") or {}).get("type", "") if isinstance(spec, Mapping)
                else "",
                "seeds": seeds, "trials": metadata.get("trials"), "done": len(rows)},
        "schedule": [c["trial"] for c in metadata.get("schedule", []) if "trial" in c],
        "metrics": {"names": names,
                    "rows": [[r.get("seed"), r.get("trial"), *(r.get(n) for n in names)]
                             for r in rows]},
        "trials": [cache.trial(path, period, logs[(s, t)], every) for s, t, path in recorded],
        "panels": _panels(pm, run_dir, metadata),
    }


# --- the page ---------------------------------------------------------------------------------


def _asset(name: str) -> str:
    return resources.files("ethogram.runner.viewpage").joinpath(name).read_text(encoding="utf-8")


def page_html(data: Mapping[str, Any]) -> str:
    """The self-contained page showing ``data`` (see :func:`run_data`)."""
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    script = "\n".join(_asset(name) for name in SCRIPTS)
    title = str(data.get("run", {}).get("name", "run"))
    title = title.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return (_asset("page.html")
            .replace("{{title}}", title)
            .replace("{{style}}", _asset("page.css"))
            .replace("{{data}}", payload)
            .replace("{{script}}", script))


def write_view(run_dir: str | Path, out: str | Path | None = None,
               pm: PluginManager | None = None) -> Path:
    """Write the page of ``run_dir`` to ``out`` (default ``RUN_DIR/view.html``)."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise UserError(f"{run_dir}: no such directory; give a directory written by "
                        f"'ethogram run'")
    out = Path(out) if out is not None else run_dir / "view.html"
    if out.suffix.lower() not in (".html", ".htm"):
        raise UserError(f"--out {out}: the page is HTML; give a file ending in .html")
    if pm is None:
        from ethogram.plugins import get_plugin_manager

        pm = get_plugin_manager()
    html = page_html(run_data(run_dir, pm))
    with rundir.writing(out):
        rundir.write_atomic(out, html)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(out, 0o666 & ~umask)  # a page to share: the usual mode, not the temp's 0600
    return out
