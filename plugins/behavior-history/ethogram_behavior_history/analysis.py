"""The measurements behind each claim of the P2 reproduction page.

:mod:`ethogram_behavior_history.reproduce` writes, per configuration, what the runs gave; this
module answers the questions a reader of P2 asks of those numbers before believing a match:

* **tree shape** — why a tree is the size it is: how many task trials the learner saw, how long
  they were (TT, and cycles per trial), how many behavior changes a stored path holds, how many
  trials each stored path carries (reuse), and the node count at the 60th task trial and at the
  60th run trial (P2 Fig. 10 plots the Searching tree of configuration (b) up to trial 60);
* **alternatives** — recommended alternative behaviors per task trial *and* per 100 s spent in
  the task, since trial lengths differ between configurations;
* **criteria** — how often TM, UO and GOT chose, how often eval(t) < E(eval) found every option
  already tried at the node (the GOT condition of §2.3), and how deep in the tree choices are
  made;
* **specialisation** — whether two learning Pioneers of one run differ more than two Pioneers
  of *separate* runs do (the chance baseline of "two Pioneers specialise differently", §4.2);
* **outcomes** — seconds per delivery per seed, with 95 % t intervals and permutation tests
  between variants (:mod:`ethogram.runner.stats`).

Every function reads learners restored from a run's checkpoints (:func:`learners_of`) or the
run's ``metrics.jsonl``; nothing is re-run.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from typing import Any

from ethogram.types import OBSERVE

from ethogram_behavior_history._learner import BehaviorHistory

__all__ = [
    "FIG10_TRIAL",
    "tree_shape",
    "alternatives_rate",
    "criterion_shares",
    "best_options",
    "specialisation",
    "seed_delivery_times",
    "seed_delivery_rates",
    "compare_variants",
]

#: the trial up to which P2 Fig. 10 plots the Searching tree of configuration (b)
FIG10_TRIAL = 60
#: control cycles per second of the forager (control_period 0.1 s)
CYCLES_PER_SECOND = 10.0

Learners = Mapping[tuple[int, str, str], BehaviorHistory]


def _mean(values: Sequence[float]) -> float:
    values = [float(v) for v in values]
    return sum(values) / len(values) if values else math.nan


def _nodes_at(log: Sequence[Mapping[str, Any]], *, task_trial: int | None = None,
              run_trial: int | None = None) -> int | None:
    """Nodes after task trial ``task_trial``, or after the last task trial that ended within
    the first ``run_trial`` run trials; ``None`` if the run did not get that far."""
    if task_trial is not None:
        return log[task_trial - 1]["nodes"] if len(log) >= task_trial else None
    if not log or log[-1]["run_trial"] < run_trial - 1:
        return None
    before = [r for r in log if r["run_trial"] < run_trial]
    return before[-1]["nodes"] if before else None


def tree_shape(learner: BehaviorHistory, task: str) -> dict[str, Any]:
    """What the tree of ``task`` holds and why it has that many nodes (see module doc)."""
    tree = learner.trees[task]
    log = learner.trial_log(task)
    ends = tree.ends()
    stored = tree.root.n if tree.root is not None else 0
    return {
        "task trials": len(log),
        "run trials": (log[-1]["run_trial"] + 1) if log else 0,
        "cycles per task trial": _mean([r["cycles"] for r in log]),
        "TT": log[-1]["TT"] if log else 0.0,
        "nodes": tree.node_count(),
        "paths": tree.paths,
        "stored trials": stored,
        "trials per path": stored / tree.paths if tree.paths else 0.0,
        # symbols runs of a stored path: its nodes from the root, the end node left out
        "behavior changes per path": _mean([len(e.path()) - 1 for e in ends]),
        "nodes per path": tree.node_count() / tree.paths if tree.paths else 0.0,
        "nodes at task trial 60": _nodes_at(log, task_trial=FIG10_TRIAL),
        "nodes at run trial 60": _nodes_at(log, run_trial=FIG10_TRIAL),
    }


def alternatives_rate(learner: BehaviorHistory, task: str) -> dict[str, float]:
    """Alternative behaviors recommended (TM, UO or GOT; not Observe) per task trial and per
    100 s of the task (the task trials' cycles over the whole run)."""
    log = learner.trial_log(task)
    alternatives = sum(1 for c in learner.choice_trace(task)
                       if c.criterion != "default" and c.option != OBSERVE)
    seconds = sum(r["cycles"] for r in log) / CYCLES_PER_SECOND
    return {"per task trial": alternatives / len(log) if log else 0.0,
            "per 100 s of the task": 100.0 * alternatives / seconds if seconds else 0.0,
            "seconds in the task": seconds}


def criterion_shares(learner: BehaviorHistory, task: str) -> dict[str, float]:
    """How the recommendations of ``task`` were made.

    ``TM``, ``UO``, ``GOT`` (% of the recommendations, the default Observe of new paths left
    out), ``default`` (their number), ``per task trial`` (recommendations), ``GOT when
    eval<E`` (% of the UO and GOT choices that found every option tried at the node: the
    condition for GOT in §2.3), ``depth`` (mean number of symbols from the root to where the
    choices were made).
    """
    choices = learner.choice_trace(task)
    made = [c for c in choices if c.criterion != "default"]
    counts = {k: sum(1 for c in made if c.criterion == k) for k in ("TM", "UO", "GOT")}
    below = counts["UO"] + counts["GOT"]
    trials = len(learner.trial_log(task))
    share = {k: 100.0 * v / len(made) if made else 0.0 for k, v in counts.items()}
    uo = [c.option for c in made if c.criterion == "UO"]
    picks = ", ".join(f"{o} {100.0 * uo.count(o) / len(uo):.0f}"
                      for o in learner.options if uo.count(o)) if uo else "-"
    return {**share, "recommendations": float(len(made)), "UO picks (%)": picks,
            "default": float(len(choices) - len(made)),
            "per task trial": len(made) / trials if trials else 0.0,
            "GOT when eval<E": 100.0 * counts["GOT"] / below if below else 0.0,
            "GOT per task trial": counts["GOT"] / trials if trials else 0.0,
            "depth": _mean([len(c.position) for c in made])}


def best_options(learner: BehaviorHistory) -> dict[str, str | None]:
    """Per task, the option with the best E_i at the first junction now."""
    out = {}
    for task in learner.trees:
        junction = learner.first_junction(task)
        expected = learner.option_expectations(junction) if junction is not None else {}
        out[task] = max(expected, key=expected.get) if expected else None
    return out


def _differs(a: Mapping[str, str | None], b: Mapping[str, str | None],
             tasks: Sequence[str]) -> bool:
    return any(a.get(t) != b.get(t) for t in tasks)


def specialisation(learners: Learners, tasks: Sequence[str] = ("S", "H")) -> dict[str, Any]:
    """Two learning Pioneers of one run against two of separate runs (the chance baseline).

    Within: for each seed with two learners, whether their preferred options (best E_i at the
    first junction) differ in at least one of ``tasks``, and per task; the absolute difference
    of their Searching tree sizes. Between: the same for every pair of learners of *different*
    seeds (the first robot of one seed with the second of another), which share no history:
    what "differ" gives by chance. ``p`` is the share of random pairings of the robots into
    same-size groups of pairs whose difference rate is at least the within-run one (a
    permutation test; small values mean the robots of one run differ more than chance).
    """
    by_seed: dict[int, list[tuple[str, BehaviorHistory]]] = {}
    for (seed, agent, _name), learner in sorted(learners.items()):
        by_seed.setdefault(seed, []).append((agent, learner))
    pairs = {s: robots[:2] for s, robots in by_seed.items() if len(robots) >= 2}
    if not pairs:
        return {}
    prefs = {(s, i): best_options(lr) for s, robots in pairs.items()
             for i, (_a, lr) in enumerate(robots)}
    sizes = {(s, i): lr.trees["S"].node_count() if "S" in lr.trees else 0
             for s, robots in pairs.items() for i, (_a, lr) in enumerate(robots)}
    seeds = sorted(pairs)
    within = [(s, 0, s, 1) for s in seeds]
    between = [(s, 0, t, 1) for s in seeds for t in seeds if s != t]

    def rate(group: Sequence[tuple[int, int, int, int]], task_list: Sequence[str]) -> float:
        return _mean([_differs(prefs[(a, i)], prefs[(b, j)], task_list) for a, i, b, j in group])

    def size_gap(group: Sequence[tuple[int, int, int, int]]) -> float:
        return _mean([abs(sizes[(a, i)] - sizes[(b, j)]) for a, i, b, j in group])

    observed = rate(within, tasks)
    # permutation: pair the 2n robots at random into n pairs, many times (all pairings when few)
    robots = [(s, i) for s in seeds for i in (0, 1)]
    pairings = list(_pairings(robots)) if len(robots) <= 10 else None
    if pairings is None:
        import numpy as np

        rng = np.random.default_rng(0)
        pairings = []
        for _ in range(20_000):
            order = [robots[k] for k in rng.permutation(len(robots))]
            pairings.append([(order[2 * k], order[2 * k + 1]) for k in range(len(seeds))])
    rates = [_mean([_differs(prefs[a], prefs[b], tasks) for a, b in pairing])
             for pairing in pairings]
    return {
        "seeds": len(seeds),
        "within": observed,
        "between": rate(between, tasks),
        "within by task": {t: rate(within, [t]) for t in tasks},
        "between by task": {t: rate(between, [t]) for t in tasks},
        "p": _mean([r >= observed - 1e-12 for r in rates]),
        "size gap within": size_gap(within),
        "size gap between": size_gap(between),
        "pairs": {s: (prefs[(s, 0)], prefs[(s, 1)], sizes[(s, 0)], sizes[(s, 1)])
                  for s in seeds},
    }


def _pairings(items: Sequence[Any]):
    """Every way to split ``items`` (even count) into unordered pairs."""
    if not items:
        yield []
        return
    first, rest = items[0], items[1:]
    for k in range(len(rest)):
        for tail in _pairings(rest[:k] + rest[k + 1:]):
            yield [(first, rest[k]), *tail]


def seed_delivery_times(rows: Sequence[Mapping[str, Any]], *, first_trial: int = 0
                        ) -> dict[int, float]:
    """Per seed, simulated seconds per delivery over the trials from ``first_trial`` on."""
    out = {}
    for seed in sorted({r["seed"] for r in rows}):
        mine = [r for r in rows if r["seed"] == seed and r["trial"] >= first_trial]
        sim = sum(float(r.get("sim_time", 0.0)) for r in mine)
        delivered = sum(int(r.get("events.delivered", 0)) for r in mine)
        out[seed] = sim / delivered if delivered else math.nan
    return out


def seed_delivery_rates(rows: Sequence[Mapping[str, Any]], *, first_trial: int = 0
                        ) -> dict[int, float]:
    """Per seed, deliveries per hour simulated over the trials from ``first_trial`` on (0 for a
    seed that delivered nothing: its seconds per delivery would be infinite)."""
    out = {}
    for seed in sorted({r["seed"] for r in rows}):
        mine = [r for r in rows if r["seed"] == seed and r["trial"] >= first_trial]
        sim = sum(float(r.get("sim_time", 0.0)) for r in mine)
        delivered = sum(int(r.get("events.delivered", 0)) for r in mine)
        out[seed] = 3600.0 * delivered / sim if sim else math.nan
    return out


def compare_variants(rows: Mapping[str, Sequence[Mapping[str, Any]]], *,
                     first_trial: int = 0) -> dict[str, Any]:
    """Deliveries per hour per variant (mean over seeds, 95 % t interval) and the permutation
    p-value of every pair of variants, from trial ``first_trial`` on, with each p after Holm's
    correction for testing every pair (``"holm"``: a difference is claimed from it).

    The statistics are on the rate, not on seconds per delivery: a seed that delivers nothing
    has rate 0 but no finite seconds per delivery, and leaving it out would favour the variant
    that fails most (random choice after (d)'s switch, two seeds of six)."""
    from ethogram.runner.stats import holm, permutation_p, t_interval

    per_seed = {v: seed_delivery_rates(r, first_trial=first_trial) for v, r in rows.items()}
    seconds = {v: seed_delivery_times(r, first_trial=first_trial) for v, r in rows.items()}
    summary = {v: t_interval(list(s.values())) for v, s in per_seed.items()}
    tests = {(a, b): permutation_p(list(per_seed[a].values()), list(per_seed[b].values()))
             for a, b in itertools.combinations(per_seed, 2)}
    adjusted = dict(zip(tests, holm(list(tests.values()))))
    return {"per seed": per_seed, "seconds": seconds, "summary": summary, "p": tests,
            "holm": adjusted}


# --- Markdown ------------------------------------------------------------------------------


def markdown_table(rows: Sequence[Sequence[Any]], header: Sequence[str]) -> str:
    """A Markdown table; floats with one decimal, ``None`` as ``-``."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        lines.append("| " + " | ".join(_cell(v) for v in row) + " |")
    return "\n".join(lines)


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return "-" if math.isnan(value) else f"{value:.1f}"
    return "-" if value is None else str(value)


def _label(task: str) -> str:
    from ethogram_behavior_history._learner import TASK_NAMES

    return TASK_NAMES.get(task, task)


def shape_section(learners: Learners) -> list[str]:
    """'What the trees hold': :func:`tree_shape` per seed, robot and task."""
    rows = []
    for (seed, agent, _n), learner in learners.items():
        for task in sorted(learner.trees, key="SH".find):
            t = tree_shape(learner, task)
            rows.append((seed, agent, _label(task), t["run trials"], t["task trials"],
                         t["cycles per task trial"], t["TT"], t["nodes"], t["paths"],
                         t["trials per path"], t["behavior changes per path"],
                         t["nodes at task trial 60"], t["nodes at run trial 60"]))
    return ["#### What the trees hold", "",
            "Task trials against run trials (every block lost ends a Homing trial and starts a "
            "Searching one, so the learner sees more task trials than the run has trials); "
            "mean length of a task trial and TT (the mean of the last 10) in cycles of 0.1 s; "
            "the stored paths (d = 25), how many of the stored trials each carries (root n / "
            "paths: above 1 when trials reuse a path), the behavior changes (symbol runs) along "
            "a stored path, and the node count after the 60th task trial and after run trial 60 "
            "(P2 Fig. 10's horizon).", "",
            markdown_table(rows, ["seed", "robot", "task", "run trials", "task trials",
                                  "cycles per task trial", "TT", "nodes", "paths",
                                  "trials per path", "behavior changes per path",
                                  "nodes at task trial 60", "nodes at run trial 60"]), ""]


def choices_section(learners: Learners) -> list[str]:
    """'How the choices were made': alternatives rates and TM/UO/GOT shares per task."""
    rows = []
    for (seed, agent, _n), learner in learners.items():
        for task in sorted(learner.trees, key="SH".find):
            a = alternatives_rate(learner, task)
            c = criterion_shares(learner, task)
            rows.append((seed, agent, _label(task), a["per task trial"],
                         a["per 100 s of the task"], c["per task trial"], c["TM"], c["UO"],
                         c["GOT"], c["GOT when eval<E"], c["GOT per task trial"], c["depth"],
                         c["UO picks (%)"]))
    return ["#### How the choices were made", "",
            "Alternative behaviors recommended per task trial and per 100 s spent in the task; "
            "recommendations per task trial (the default Observe of new paths left out) and "
            "the share each criterion made (TM: eval(t) >= E(eval); UO and GOT: eval(t) < "
            "E(eval), GOT only when every option was already tried at the node, §2.3); of the "
            "choices made with eval(t) < E(eval), the share that found every option tried "
            "(GOT); GOT choices per task trial; and the mean depth (symbols from the root) of "
            "the node where choices were made; and which options UO picked (an option "
            "counts as tried at a node only once a sub-path showing it is stored there: one "
            "recommended that never got control — Turn-randomly sits below the task-behaviors, "
            "Follow-side needs a wall — stays untried, and UO offers it again).", "",
            markdown_table(rows, ["seed", "robot", "task", "alternatives per task trial",
                                  "alternatives per 100 s", "recommendations per task trial",
                                  "TM (%)", "UO (%)", "GOT (%)", "GOT when eval<E (%)",
                                  "GOT per task trial", "depth of choices",
                                  "options UO picked (%)"]), ""]


def specialisation_section(learners: Learners) -> list[str]:
    """'Do the two Pioneers specialise?': :func:`specialisation` as Markdown (empty with fewer
    than two learning robots per seed)."""
    s = specialisation(learners)
    if not s:
        return []
    rows = [(seed, a.get("S"), b.get("S"), a.get("H"), b.get("H"), na, nb)
            for seed, (a, b, na, nb) in s["pairs"].items()]
    return ["#### Do the two Pioneers specialise differently? Against chance", "",
            "Preferred option (best E_i at the first junction, end of the run) of each "
            "Pioneer, and its Searching tree size:", "",
            markdown_table(rows, ["seed", "pioneer_0 Searching", "pioneer_1 Searching",
                                  "pioneer_0 Homing", "pioneer_1 Homing",
                                  "pioneer_0 Searching nodes", "pioneer_1 Searching nodes"]), "",
            "The two Pioneers of one run against a Pioneer of one run and the other robot of "
            "another run (they share no history, so whatever differs between them differs by "
            "chance):", "",
            markdown_table([
                ("same run", s["within"] * 100, s["within by task"]["S"] * 100,
                 s["within by task"]["H"] * 100, s["size gap within"]),
                ("separate runs (chance)", s["between"] * 100,
                 s["between by task"]["S"] * 100, s["between by task"]["H"] * 100,
                 s["size gap between"])],
                ["pairs", "prefer differently, either task (%)", "Searching (%)", "Homing (%)",
                 "Searching tree size gap (nodes)"]), "",
            f"Share of all pairings of the {2 * s['seeds']} Pioneers into pairs whose "
            f"difference rate is at least the same-run one (permutation test): "
            f"p = {s['p']:.2f}.", ""]


def variants_section(rows: Mapping[str, Sequence[Mapping[str, Any]]], *,
                     first_trial: int = 0, title: str = "") -> list[str]:
    """Deliveries per hour per variant with 95 % t intervals over seeds and the permutation
    p-value of each pair of variants, alone and after Holm's correction (and, per seed, seconds
    per delivery)."""
    result = compare_variants(rows, first_trial=first_trial)
    table = [(v, len(result["per seed"][v]), m, f"{lo:.2f} .. {hi:.2f}",
              ", ".join(f"{x:.2f}" for x in result["per seed"][v].values()),
              ", ".join("none delivered" if math.isnan(x) else f"{x:.0f}"
                        for x in result["seconds"][v].values()))
             for v, (m, lo, hi) in result["summary"].items()]
    table = [(v, n, f"{m:.2f}", *rest) for v, n, m, *rest in table]
    tests = [(f"{a} vs {b}", f"{p:.3f}", f"{result['holm'][(a, b)]:.3f}")
             for (a, b), p in result["p"].items()]
    return [title, "", markdown_table(table, ["variant", "seeds", "deliveries per hour (mean "
                                              "of seeds)", "95 % t interval", "per seed",
                                              "s per delivery, per seed"]), "",
            markdown_table(tests, ["pair", "p (two-sided permutation test over seeds)",
                                   f"Holm p (corrected for the {len(tests)} pairs)"]), ""]
