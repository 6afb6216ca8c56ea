"""The summary table at the top of the P2 reproduction page: P2's claim | P2's figure | ours |
reproduced / partly / not, with the reason.

Each row is computed from the run directories the reproduction wrote (``--out``), by a rule
stated in its function, so that the verdict moves with the numbers: a row whose
configuration was not run says so. The reasons name the measurement behind them (the sections
"What the trees hold", "How the choices were made" and the alternatives diagnostic,
:mod:`ethogram_behavior_history.alternatives`).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ethogram.types import OBSERVE

from ethogram_behavior_history.analysis import (
    alternatives_rate,
    best_options,
    compare_variants,
    criterion_shares,
    markdown_table,
    specialisation,
    tree_shape,
)

__all__ = ["HEADER", "binomial_tail", "fisher_greater", "summary_rows", "summary_table"]

HEADER = ["P2's claim", "P2's figure", "ours", "reproduced?"]
#: the middle of P2 Fig. 10's ~200-250 Searching nodes by trial 60
FIG10_NODES = 225
#: GOT recommendations per Searching trial P2 implies for (b): Follow-side by GOT in 37 of the
#: 50 trials stored in the tree (§4.1)
P2_GOT_PER_TRIAL = 37 / 50

Learners = Mapping[tuple[int, str, str], Any]


def _span(values: Sequence[float], fmt: str = "{:.0f}") -> str:
    values = [v for v in values if v is not None and not math.isnan(v)]
    if not values:
        return "-"
    lo, hi = min(values), max(values)
    return fmt.format(lo) if fmt.format(lo) == fmt.format(hi) else \
        f"{fmt.format(lo)}–{fmt.format(hi)}"


def _ordinal(k: int) -> str:
    return {1: "1st", 2: "2nd", 3: "3rd"}.get(k, f"{k}th")


def _count(options: Sequence[str | None]) -> str:
    counts = Counter(o or "none" for o in options)
    return ", ".join(f"{o} {n}" for o, n in counts.most_common())


def _per_task(learners: Learners, task: str, fn: Callable[[Any, str], Any]) -> list[Any]:
    return [fn(lr, task) for lr in learners.values() if task in lr.trees]


def _trials(runs: Mapping[str, Learners]) -> list[str] | None:
    """P2's trial counts are run trials; the learner's unit is the task trial."""
    if not runs:
        return None
    parts, ratios = [], []
    for name, learners in runs.items():
        shapes = _per_task(learners, "S", tree_shape)
        these = [s["task trials"] / s["run trials"] for s in shapes if s["run trials"]]
        ratios += these
        parts.append(f"({name}) {_span([s['run trials'] for s in shapes])} run, "
                     f"{_span([s['task trials'] for s in shapes])} Searching trials")
    return ["Experiments of P2's length", "(a) 60–115, (b) 40–120, (c) ~45, (e) 60–80 trials",
            "; ".join(parts),
            f"run trials as P2's; the learner sees {_span(ratios, '{:.1f}')} times as many "
            f"Searching trials (each lost block starts one), so its trees and tables have had "
            f"more trials than P2's"]


def _alternatives(runs: Mapping[str, Learners]) -> list[str] | None:
    """(a): fewest alternatives per Searching trial — and per 100 s of Searching?"""
    if "a" not in runs:
        return None
    rates = {n: _per_task(lr, "S", alternatives_rate) for n, lr in runs.items()
             if n != "e2"}
    per_trial = {n: sum(r["per task trial"] for r in v) / len(v) for n, v in rates.items() if v}
    per_time = {n: sum(r["per 100 s of the task"] for r in v) / len(v)
                for n, v in rates.items() if v}
    ours = ("Searching, alternatives per task trial (mean of seeds): "
            + ", ".join(f"({n}) {v:.2f}" for n, v in per_trial.items())
            + "; per 100 s of Searching: "
            + ", ".join(f"({n}) {v:.2f}" for n, v in per_time.items()))
    fewest_trial = min(per_trial, key=per_trial.get) == "a"
    fewest_time = min(per_time, key=per_time.get) == "a"
    if fewest_trial and fewest_time:
        verdict = "reproduced: (a) uses the fewest both per trial and per unit of time"
    elif fewest_trial:
        rank = sorted(per_time, key=per_time.get, reverse=True).index("a") + 1
        where = ("the most of the" if rank == 1 else f"the {_ordinal(rank)} most of the")
        verdict = (f"partly: fewest per trial, but (a)'s trials are the shortest; per 100 s of "
                   f"Searching (a) uses {where} {len(per_time)} configurations, so the numbers "
                   f"do not show alternatives kept for when they are needed")
    else:
        verdict = "not: (a) does not use the fewest alternatives"
    return ["Alternative behaviors are used only when needed (a)", "§4.1 (text)", ours, verdict]


def _follow_side(runs: Mapping[str, Learners]) -> list[str] | None:
    """(b): Follow-side (and Rest) best for Searching; Follow-side highest in the GOT."""
    if "b" not in runs:
        return None
    learners = runs["b"]
    best = [best_options(lr).get("S") for lr in learners.values()]
    got_best = []
    for lr in learners.values():
        rows = [r for r in lr.got["S"].rows(lr.options) if r[2]]
        got_best.append(max(rows, key=lambda r: r[1])[0] if rows else None)
    fs = [dict((o, m) for o, m, _u in lr.got["S"].rows(lr.options)).get("follow_side")
          for lr in learners.values()]
    n = len(best)
    hits = sum(o in ("follow_side", "rest") for o in best)
    f_got = sum(o == "follow_side" for o in got_best)
    ours = (f"best E_i at the first junction: {_count(best)}; best in the GOT: "
            f"{_count(got_best)}; Follow-side's GOT score {_span(fs)} %")
    if hits > n / 2 and f_got > n / 2:
        return ["Searching in (b) learns Follow-side and Rest; Follow-side best in the GOT",
                "Fig. 5, Table 1 (Follow-side 56 %)", ours, "reproduced"]
    k = max(len(lr.options) for lr in learners.values())
    p_hits = binomial_tail(hits, n, 2 / k)
    if p_hits < 0.05 or f_got > n / 2:
        verdict = (f"partly: Follow-side or Rest preferred on {hits} of {n} seeds (p = "
                   f"{p_hits:.3f} against a uniform preference), Follow-side best in the GOT "
                   f"on {f_got}")
    else:
        verdict = (f"not reproduced: Follow-side or Rest preferred on {hits} of {n} seeds, no "
                   f"more than a uniform preference among the {k} options gives ({2 / k:.0%} "
                   f"of seeds), Follow-side best in the GOT on {f_got}")
    verdict += ("; measured cause: Follow-side keeps the robot along the wall, where the "
                "centre block is rarely in view, and subsumes Searching-block when it is "
                "(see \"Why Follow-side does not pay in (b)\")")
    return ["Searching in (b) learns Follow-side and Rest; Follow-side best in the GOT",
            "Fig. 5, Table 1 (Follow-side 56 %)", ours, verdict]


def _fig10(runs: Mapping[str, Learners]) -> list[str] | None:
    """(b): the Searching tree at about 200–250 nodes by trial 60 (Fig. 10)."""
    if "b" not in runs:
        return None
    shapes = _per_task(runs["b"], "S", tree_shape)
    ours = (f"(b) Searching: {_span([s['nodes at task trial 60'] for s in shapes])} nodes after "
            f"60 task trials, {_span([s['nodes at run trial 60'] for s in shapes])} after 60 run "
            f"trials, {_span([s['nodes'] for s in shapes])} at the end; "
            f"{_span([s['behavior changes per path'] for s in shapes])} behavior changes per "
            f"stored path, {_span([s['trials per path'] for s in shapes], '{:.1f}')} trials per "
            f"path")
    plateau = all(s["paths"] >= 25 for s in shapes)
    at60 = sorted(s["nodes at task trial 60"] for s in shapes
                  if s["nodes at task trial 60"] is not None)
    ratio = at60[len(at60) // 2] / FIG10_NODES if at60 else math.nan
    per_path = sorted(s["nodes"] / s["paths"] for s in shapes if s["paths"])
    if not plateau:
        verdict = "not: fewer than d = 25 paths were stored"
    elif 0.75 <= ratio <= 1.25:
        verdict = "reproduced: the count levels off at P2's size once d = 25 paths are stored"
    else:
        verdict = (f"partly: the count levels off once d = 25 paths are stored, as in Fig. 10, "
                   f"but at {ratio:.1f} x P2's size (median after 60 task trials against "
                   f"{FIG10_NODES}): {per_path[len(per_path) // 2]:.0f} nodes per stored path "
                   f"against P2's ~{FIG10_NODES // 25}: a stored Searching path holds "
                   f"{_span([s['behavior changes per path'] for s in shapes])} behavior "
                   f"changes and carries {_span([s['trials per path'] for s in shapes], '{:.1f}')}"
                   f" stored trials (reuse would share nodes)")
    return ["The Searching tree's node count stabilises (b)", "Fig. 10: ~200–250 by trial 60",
            ours, verdict]


def binomial_tail(k: int, n: int, q: float) -> float:
    """P(X >= k) for X ~ Binomial(n, q): how often chance does at least as well."""
    return sum(math.comb(n, i) * q ** i * (1 - q) ** (n - i) for i in range(k, n + 1))


def fisher_greater(a: int, n: int, b: int, m: int) -> float:
    """One-sided Fisher exact p that a of n is a higher rate than b of m (hypergeometric)."""
    total, hits = n + m, a + b
    denominator = math.comb(total, hits)
    return sum(math.comb(n, i) * math.comb(m, hits - i)
               for i in range(a, min(n, hits) + 1)) / denominator


def _strategies(runs: Mapping[str, Learners], name: str, claim: str, figure: str,
                wanted: Sequence[str]) -> list[str] | None:
    """P2's strategies for configuration ``name`` against the seeds' preferred options, and
    against chance: P2 names several strategies, so "the preferred option is one of P2's"
    is met by a uniform preference among the options len(wanted) / len(options) of the time."""
    if name not in runs:
        return None
    learners = list(runs[name].values())
    best = [best_options(lr).get("S") for lr in learners]
    n, k = len(best), max(len(lr.options) for lr in learners)
    hits = sum(o in wanted for o in best)
    p_hits = binomial_tail(hits, n, len(wanted) / k)
    # P2's first-named strategy is the one tested on its own (named before the runs, so no
    # correction for picking the most common option after them)
    first, t = wanted[0], sum(o == wanted[0] for o in best)
    p_first = binomial_tail(t, n, 1 / k)
    top, most = Counter(best).most_common(1)[0]
    if t > n / 2 and p_first < 0.05:
        verdict = (f"reproduced: {first}, P2's first-named strategy, preferred on {t} of {n} "
                   f"seeds (a uniform preference among the {k} options: p = {p_first:.3f})")
    elif hits > n / 2 and p_hits < 0.05:
        verdict = f"reproduced: {hits} of {n} seeds prefer one of P2's (p = {p_hits:.3f})"
    elif hits > n / 2:
        verdict = (f"consistent, not beyond chance: {hits} of {n} seeds prefer one of P2's "
                   f"options, but they are {len(wanted)} of the {k} (a uniform preference: "
                   f"p = {p_hits:.2f}); P2's first-named, {first}, on {t} (p = "
                   f"{p_first:.2f}), the most common, {top}, on {most}")
    else:
        verdict = f"partly: {hits} of {n} seeds" if hits else "not"
    return [claim, figure, f"Searching, best E_i at the first junction: {_count(best)}",
            verdict + f" (P2's options: {', '.join(wanted)})"]


def _switch(runs: Mapping[str, Learners]) -> list[str] | None:
    """(d): the preferred Searching option changes after the switch."""
    if "d" not in runs:
        return None
    from ethogram_behavior_history.reproduce import CONFIGURATIONS, across_switch

    switch = CONFIGURATIONS["d"].switch[0]
    moved = [across_switch(lr.trial_log("S"), switch) for lr in runs["d"].values()]
    moved = [m for m in moved if m]
    if not moved:
        return None
    changed = sum(m[2] == "yes" for m in moved)
    # the drift without a switch over as many run trials: (d) before its switch, and (b)
    gap = CONFIGURATIONS["d"].trials - switch
    drift = []
    for lr in runs["d"].values():
        drift.append(across_switch([r for r in lr.trial_log("S") if r["run_trial"] < switch],
                                   switch - gap))
    for lr in runs.get("b", {}).values():
        drift.append(across_switch(lr.trial_log("S"), CONFIGURATIONS["b"].trials - gap))
    drift = [m for m in drift if m]
    drifted = sum(m[2] == "yes" for m in drift)
    ours = (f"preferred Searching option changed on {changed} of {len(moved)} seeds in the "
            f"{gap} run trials after the switch; without a switch, over {gap} run trials "
            f"((d) trials {switch - gap}–{switch}, (b) {CONFIGURATIONS['b'].trials - gap}–"
            f"{CONFIGURATIONS['b'].trials}), on {drifted} of {len(drift)}; nodes "
            f"{_span([m[3] for m in moved])} before, up to {_span([m[4] for m in moved])}, "
            f"{_span([m[5] for m in moved])} at the end")
    p = fisher_greater(changed, len(moved), drifted, len(drift)) if drift else math.nan
    if changed > len(moved) / 2 and p < 0.05:
        verdict = f"reproduced: it changes more often than without a switch (Fisher p = {p:.3f})"
    else:
        verdict = (f"not beyond the drift: the preferred option changed on {changed} of "
                   f"{len(moved)} seeds after the switch and on {drifted} of {len(drift)} over "
                   f"as many run trials without one (one-sided Fisher p = {p:.2f})")
    return ["After the switch (b) -> (c) the strategy changes and the node count re-stabilises",
            "Figs. 11, 12: by trial 87", ours, verdict]


def _got_role(runs: Mapping[str, Learners]) -> list[str] | None:
    """The GOT recommends often ((b): Follow-side by GOT in 37 of 50 stored trials)."""
    if "b" not in runs:
        return None
    parts, shares = [], []
    for name, learners in runs.items():
        c = _per_task(learners, "S", criterion_shares)
        if not c:
            continue
        if name == "b":  # P2's account is of (b)
            shares += [x["GOT per task trial"] for x in c]
        parts.append(f"({name}) TM {_span([x['TM'] for x in c])} %, UO "
                     f"{_span([x['UO'] for x in c])} %, GOT {_span([x['GOT'] for x in c])} %")
    ours = "Searching recommendations: " + "; ".join(parts)
    top = max(shares, default=0.0)
    verdict = (f"not: in (b) at most {top:.2f} GOT choices per Searching trial against P2's "
               f"{P2_GOT_PER_TRIAL:.2f}; eval(t) is mostly >= E(eval) (TM), and when it is "
               f"not the node rarely has every option tried — choices are made deep in long, "
               f"unshared paths, and an option that never got control stays untried — so UO "
               f"answers (\"How the choices were made\")" if top < P2_GOT_PER_TRIAL / 2 else
               f"partly: in (b) up to {top:.2f} GOT choices per Searching trial against P2's "
               f"{P2_GOT_PER_TRIAL:.2f}" if top < P2_GOT_PER_TRIAL else "reproduced")
    return ["GOT choices drive the (b) strategy", "§4.1: Follow-side by GOT in 37 of 50 trials",
            ours, verdict]


def _specialise(runs: Mapping[str, Learners]) -> list[str] | None:
    if "e2" not in runs:
        return None
    s = specialisation(runs["e2"])
    if not s:
        return None
    ours = (f"prefer differently in a task: {100 * s['within']:.0f} % of same-run pairs against "
            f"{100 * s['between']:.0f} % of pairs from separate runs (chance); permutation "
            f"p = {s['p']:.2f}; Searching tree size gap {s['size gap within']:.0f} vs "
            f"{s['size gap between']:.0f} nodes")
    verdict = ("reproduced: the Pioneers of one run differ more than chance" if s["p"] < 0.05
               else "not beyond chance: Pioneers of separate runs differ as often")
    return ["Two Pioneers specialise differently (e2)", "§4.2: trees of 468 vs 256 nodes", ours,
            verdict]


def _outcome(dirs: Mapping[str, Mapping[str, Path]]) -> list[list[str]]:
    """Not a P2 claim: the learner against no alternative behaviors and random choice."""
    from ethogram_behavior_history.reproduce import CONFIGURATIONS, _metric_rows

    out = []
    for name in ("d", "e"):
        variants = dirs.get(name, {})
        if len(variants) < 3:
            continue
        rows = {v: _metric_rows(d) for v, d in variants.items()}
        switch = CONFIGURATIONS[name].switch
        parts, verdicts = [], []
        for label, first in (("whole run", 0),) + (
                ((f"from the switch (trial {switch[0]})", switch[0]),) if switch else ()):
            result = compare_variants(rows, first_trial=first)
            summary = result["summary"]
            parts.append(f"{label}: " + ", ".join(
                f"{v} {m:.2f} ({lo:.2f}–{hi:.2f})" for v, (m, lo, hi) in summary.items())
                + " deliveries per hour; p: " + ", ".join(
                f"{a}/{b} {p:.2g}" for (a, b), p in result["p"].items()))
            ranked = sorted(summary, key=lambda v: -summary[v][0])
            apart = [f"{a} vs {b} ({p:.2g})" for (a, b), p in result["holm"].items()
                     if p < 0.05]
            verdicts.append(f"{label}: {' > '.join(ranked)}; significant at 5 % after Holm's "
                            f"correction for the {len(result['holm'])} pairs (Holm p): "
                            + (", ".join(apart) or "no pair"))
        out.append([f"(not in P2) the learner against no alternative behaviors and random "
                    f"choice, ({name})", "-", "; ".join(parts),
                    "deliveries per hour, " + "; ".join(verdicts)])
    return out


def summary_rows(out_dir: str | Path) -> list[list[str]]:
    """Every row of the summary from the run directories under ``out_dir``."""
    from ethogram_behavior_history.reproduce import CONFIGURATIONS, VARIANTS, learners_of

    out = Path(out_dir)
    runs = {n: learners_of(out / f"{n}-history") for n in CONFIGURATIONS
            if (out / f"{n}-history" / "metrics.jsonl").is_file()}
    runs = {n: lr for n, lr in runs.items() if lr}
    dirs = {n: {v: out / f"{n}-{v}" for v in VARIANTS
                if (out / f"{n}-{v}" / "metrics.jsonl").is_file()} for n in CONFIGURATIONS}
    rows = [
        _trials(runs), _alternatives(runs), _fig10(runs), _follow_side(runs),
        _strategies(runs, "c", "Searching in (c) learns Turn-randomly, Rest, Follow-side, "
                               "Rest–Rest", "Figs. 7, 8",
                    ["turn_randomly", "rest", "follow_side"]),
        _switch(runs),
        _strategies(runs, "e", "Searching among R1s (e) learns Observe–Rest, Rest, "
                               "Turn-randomly", "§4.2, Figs. 14, 15",
                    [OBSERVE, "rest", "turn_randomly"]),
        _specialise(runs), _got_role(runs), *_outcome(dirs),
    ]
    return [r for r in rows if r]


def summary_table(out_dir: str | Path) -> str:
    """:func:`summary_rows` as Markdown."""
    return markdown_table(summary_rows(out_dir), HEADER)
