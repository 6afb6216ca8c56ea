"""Planning with statistics on bandit-like tasks with known probabilities (P3 §2).

* **bandit**: five actions whose effect follows with known probabilities ``PROBS``; the
  planner (95 % Wilson intervals, the most specific action of the non-dominated set — with
  no situation features all are equally specific, so the choice is uniform) chooses
  ``pulls`` times. At checkpoints the chosen set is compared with the non-dominated set
  recomputed from the raw counts, its size and interval widths are recorded, and so is how
  often the true probabilities fall inside their intervals.
* **contextual**: two situations in which the better action is swapped; with the situation
  as an event-type feature, the planner starts on the general event type and moves to the
  most specific one as evidence arrives.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from ethogram_reinforcement.experiments._common import figure, markdown_table, mean_ci, save, write
from ethogram_reinforcement.statistics import StatisticalPlanner, non_dominated, wilson_interval

__all__ = ["PROBS", "bandit", "contextual", "most_common", "run"]

#: the known effect probabilities of the five actions
PROBS = (0.2, 0.4, 0.55, 0.6, 0.8)
CHECKPOINTS = (5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000)


def most_common(items: list[Any]) -> Any:
    """The most frequent of ``items``; of items equally frequent, the one met first (so the
    answer does not depend on hash order)."""
    return Counter(items).most_common(1)[0][0]


def bandit(seed: int, pulls: int = 2000, probs: tuple[float, ...] = PROBS,
           confidence: float = 0.95, checkpoints: tuple[int, ...] = CHECKPOINTS,
           tie_break: str = "specific") -> dict[str, list[Any]]:
    """One run; per checkpoint: set, its agreement with the counts, widths, coverage."""
    options = tuple(f"a{i}" for i in range(len(probs)))
    planner = StatisticalPlanner(confidence=confidence, monitor_threshold=1.1,
                                 tie_break=tie_break)
    planner.bind(options)
    planner.reset(np.random.default_rng([seed, 3]))
    world = np.random.default_rng([seed, 5])
    out: dict[str, list[Any]] = {"t": [], "set": [], "agrees": [], "best_in": [],
                                 "width": [], "covered": [], "set_size": []}
    marks = [c for c in checkpoints if c <= pulls]
    for t in range(1, pulls + 1):
        option = planner.choose({})
        planner.feedback(1.0 if world.random() < probs[options.index(option)] else 0.0)
        if t in marks:
            planner.settle()
            counts = {o: planner.evidence((), o) for o in options}
            raw = {o: wilson_interval(s, n, confidence) for o, (n, s) in counts.items()}
            expected = non_dominated(raw)
            planner.request(())
            chosen = list(planner.last_set)
            out["t"].append(t)
            out["set"].append(chosen)
            out["set_size"].append(len(chosen))
            out["agrees"].append(chosen == expected)
            out["best_in"].append(options[int(np.argmax(probs))] in chosen)
            out["width"].append(float(np.mean([raw[o][1] - raw[o][0] for o in chosen])))
            out["covered"].append(float(np.mean([raw[o][0] <= p <= raw[o][1]
                                                 for o, p in zip(options, probs)])))
    return out


def contextual(seed: int, pulls: int = 1500, confidence: float = 0.95,
               tie_break: str = "specific") -> dict[str, Any]:
    """Two situations, the better action swapped; which event type answers, and the sets."""
    probs = {0: (0.7, 0.3), 1: (0.3, 0.7)}
    planner = StatisticalPlanner(confidence=confidence, state=[["situation", []]],
                                 monitor_threshold=1.1, tie_break=tie_break)
    planner.bind(("left", "right"))
    planner.reset(np.random.default_rng([seed, 7]))
    world = np.random.default_rng([seed, 9])
    specific_at = None
    better = 0
    for t in range(pulls):
        situation = int(world.random() < 0.5)
        option = planner.choose({"situation": situation})
        p = probs[situation][("left", "right").index(option)]
        better += p == max(probs[situation])
        planner.feedback(1.0 if world.random() < p else 0.0)
        if specific_at is None and all(len(planner.last_intervals[o][2]) == 1
                                       for o in ("left", "right")):
            specific_at = t
    planner.settle()
    final = {}
    for situation in (0, 1):
        planner.request((situation,))
        final[situation] = list(planner.last_set)
    return {"specific_at": specific_at, "final": final, "better": better / pulls}


def run(seeds: int = 20, pulls: int = 5000, out: Path | None = None) -> dict[str, Any]:
    """Both tasks over ``seeds`` seeds."""
    runs = [bandit(s, pulls) for s in range(seeds)]
    ctx = [contextual(s) for s in range(seeds)]
    ctx_random = [contextual(s, tie_break="random") for s in range(seeds)]
    optimistic = [bandit(s, pulls, tie_break="upper") for s in range(seeds)]
    result = {"runs": runs, "contextual": ctx, "contextual_random": ctx_random,
              "optimistic": optimistic}
    if out is not None:
        _report(result, out, seeds, pulls)
    return result


def _report(result, out: Path, seeds: int, pulls: int) -> None:
    runs = result["runs"]
    t = runs[0]["t"]
    size = np.array([r["set_size"] for r in runs], dtype=float)
    width = np.array([r["width"] for r in runs])
    fig, axes = figure(1, 2)
    m, h = mean_ci(size)
    axes[0, 0].errorbar(t, m, yerr=h, marker="o", capsize=3)
    axes[0, 0].set(xscale="log", xlabel="choices made", ylabel="size of the non-dominated set",
                   title=f"Bandit p = {PROBS}, {seeds} seeds", ylim=(0, len(PROBS) + 0.3))
    m, h = mean_ci(width)
    axes[0, 1].errorbar(t, m, yerr=h, marker="o", capsize=3, label="mean width in the set")
    axes[0, 1].plot(t, 2 * 1.96 * np.sqrt(0.25 / np.maximum(1, np.asarray(t) / len(PROBS))),
                    "--", label="2 x 1.96 sqrt(1/4 / (t/5)) (reference)")
    axes[0, 1].set(xscale="log", yscale="log", xlabel="choices made",
                   ylabel="95% Wilson interval width", title="Intervals tighten")
    for ax in axes[0]:
        ax.grid(alpha=0.3, which="both")
    axes[0, 1].legend(fontsize=8)
    save(fig, out, "planning.png")

    rows = []
    for j, tj in enumerate(t):
        sets = [tuple(r["set"][j]) for r in runs]
        common = most_common(sets)
        rows.append([tj, float(size[:, j].mean()), float(width[:, j].mean()),
                     float(np.mean([r["agrees"][j] for r in runs])),
                     float(np.mean([r["best_in"][j] for r in runs])),
                     float(np.mean([r["covered"][j] for r in runs])),
                     " ".join(common) + f" ({sets.count(common)}/{seeds})"])
    text = (f"# Planning with statistics: a bandit with known probabilities (P3 §2)\n\n"
            f"Command: `python -m ethogram_reinforcement.experiments planning --seeds {seeds} "
            f"--pulls {pulls}`\n\n"
            f"Actions a0..a4 have effect probabilities {PROBS}; 95 % Wilson intervals; the "
            f"planner takes the most specific action of the non-dominated set (P3's rule, "
            f"tie_break = \"specific\"; with no situation features every action answers from "
            f"the one event type, so all are equally specific and one is taken uniformly at "
            f"random). 'agrees' = the "
            f"set the planner answered equals the non-dominated set recomputed from the raw "
            f"counts; 'best in set' = a4 (p = 0.8) is in it; 'coverage' = fraction of the five "
            f"true probabilities inside their intervals; 'most common set' over seeds (of sets "
            f"equally common, the one met first in seed order).\n\n")
    text += markdown_table(["choices", "set size", "mean width", "agrees", "best in set",
                            "coverage", "most common set"], rows)
    opt = result["optimistic"]
    text += ("\nThe same task choosing the *highest upper bound* in the set (tie_break = "
             "\"upper\", optimistic, as UCB does) instead — mean set size:\n\n")
    text += markdown_table(["choices"] + [str(tj) for tj in t],
                           [["set size"] + [float(np.mean([r["set_size"][j] for r in opt]))
                                            for j in range(len(t))]])
    text += ("\n## Two situations, better action swapped\n\n"
             "Event types: any situation, and the situation itself; 1500 choices.\n\n")
    rows = []
    for label, ctx in (("specific (default)", result["contextual"]),
                       ("random", result["contextual_random"])):
        at = [c["specific_at"] for c in ctx if c["specific_at"] is not None]
        right = np.mean([c["final"][0] == ["left"] and c["final"][1] == ["right"] for c in ctx])
        rows.append([label, float(np.median(at)) if at else "never", f"{len(at)}/{len(ctx)}",
                     f"{right:.0%}", f"{np.mean([c['better'] for c in ctx]):.1%}"])
    text += markdown_table(["tie_break", "choices until both actions answer from the "
                            "situation (median)", "seeds", "sets exactly {left} / {right} at "
                            "the end", "choices of the better action"], rows)
    text += ("\nRead literally, P3's rule does not explore: in each situation the first "
             "action tried is the first to answer from the situation's own event type, so it is "
             "the most specific of the set and is taken again and again, while the other keeps "
             "answering from the general event type, whose interval overlaps and never gets "
             "dominated. The uniform choice (tie_break = \"random\") keeps trying every "
             "action the evidence cannot rule out and finds the better one in each situation.\n")
    write(out, "planning.md", text)
