"""Multiple goal tasks: monolithic against modular Q, the merging strategies, the hybrid (P3 §4).

Two measurements:

* **learning curves** on the food-and-water grid (Fig. 3) with Bernoulli goal activations:
  reward per step, in windows, for the monolithic Q over (position, activations), modular Q
  with nearest neighbour, greatest mass and LANN, and the hybrid — each learning online with
  the paper's exploration (policy with probability p = 0.9). ``goals`` adds goals to the two
  of Fig. 3, which makes the monolithic table 2^n times the world.
* **merging on a cluster of small goals**: goal modules are learned by random exploration on
  the ``cluster`` layout (one goal worth 1 on the left, three worth 0.7 on the right), then
  each strategy's greedy policy runs the conjunctive task (all goals active, no new
  activations) from every free cell; the measure is its discounted return as a fraction of
  the optimal one (value iteration on the true grid).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ethogram_reinforcement.envs.multigoal import MultiGoalGridEnv
from ethogram_reinforcement.experiments._common import figure, markdown_table, mean_ci, save, write
from ethogram_reinforcement.modular import HybridQ, ModularQ
from ethogram_reinforcement.qlearning import MonolithicQ

__all__ = ["LEARNERS", "make_learner", "learning_curves", "cluster", "run"]

LEARNERS = ("monolithic", "nearest_neighbour", "greatest_mass", "lann", "hybrid")
LABELS = {"monolithic": "monolithic Q", "nearest_neighbour": "modular, nearest neighbour",
          "greatest_mass": "modular, greatest mass", "lann": "modular, LANN",
          "hybrid": "hybrid (NN + monolithic)"}
COLOURS = {"monolithic": "C0", "nearest_neighbour": "C1", "greatest_mass": "C2", "lann": "C3",
           "hybrid": "C4"}
GAMMA = 0.9


def make_learner(kind: str, env: MultiGoalGridEnv, **params: Any):
    """A learner of ``kind`` for ``env``'s goals, bound to its four moves."""
    goals = list(env.goal_names)
    rewards = [f"reward_{g}" for g in goals]
    params.setdefault("gamma", GAMMA)
    if kind == "monolithic":
        learner = MonolithicQ(goals=goals, **params)
    elif kind == "hybrid":
        learner = HybridQ(goals=goals, goal_rewards=rewards, **params)
    else:
        learner = ModularQ(goals=goals, goal_rewards=rewards, merge=kind, **params)
    learner.bind(("north", "east", "south", "west"))
    return learner


def observation(env: MultiGoalGridEnv, obs: dict[str, Any], shares: list[float]) -> dict:
    """What the learner sees: position, each goal's activation and its R^i(x) (eq. 11)."""
    keys = _KEYS.get(env.goal_names)
    if keys is None:
        keys = _KEYS[env.goal_names] = [(n, f"reward_{n}") for n in env.goal_names]
    out = {"state": int(obs["position"])}
    for (name, reward_key), on, r in zip(keys, obs["active"].tolist(), shares):
        out[name] = on
        out[reward_key] = r
    return out


_KEYS: dict[tuple[str, ...], list[tuple[str, str]]] = {}


def learning_curves(seeds: int = 5, steps: int = 40_000, window: int = 2_000, goals: int = 2,
                    learners: tuple[str, ...] = LEARNERS, activation_prob: float = 0.05,
                    taken: dict[str, list[float]] | None = None) -> dict[str, np.ndarray]:
    """Reward per step in windows of ``window`` steps, per learner: (seeds, windows).

    ``taken``, if given, receives the hybrid's share of monolithic decisions in the first
    window and over the whole run, per seed.
    """
    curves = {}
    for kind in learners:
        curve = np.zeros((seeds, steps // window))
        for seed in range(seeds):
            env = MultiGoalGridEnv(layout="food_water", extra_goals=goals - 2,
                                   activation_prob=activation_prob, max_steps=steps)
            learner = make_learner(kind, env)
            learner.reset(np.random.default_rng([seed, 11]))
            obs, info = env.reset(seed=seed)
            shares = info["goal_signals"]
            for t in range(steps):
                action = ("north", "east", "south", "west").index(
                    learner.choose(observation(env, obs, shares)))
                obs, reward, _term, _trunc, info = env.step(action)
                shares = info["goal_signals"]
                learner.feedback(reward)
                curve[seed, t // window] += reward
                if kind == "hybrid" and taken is not None and t == window - 1:
                    taken.setdefault("first", []).append(_mono_share(learner))
            if kind == "hybrid" and taken is not None:
                taken.setdefault("all", []).append(_mono_share(learner))
        curves[kind] = curve / window
    return curves


def _mono_share(learner) -> float:
    total = sum(learner.taken.values())
    return learner.taken["monolithic"] / total if total else 0.0


def exact_modules(env: MultiGoalGridEnv, gamma: float = GAMMA) -> list[dict[int, list[float]]]:
    """Each goal module's exact action values on its own: Q_i(x, a) = c_i gamma^d_i(x'),
    d_i the distance from the next cell x' to the goal (reward on entering it)."""
    cells = env.width * env.height
    modules = []
    for goal, reward in zip(env.goal_cells, env.goal_rewards):
        dist = {p: 0 for p in goal}
        frontier = list(goal)
        while frontier:
            nxt = []
            for q in frontier:
                for p in range(cells):
                    if p not in dist and q in (env.model(p, a) for a in range(4)):
                        dist[p] = dist[q] + 1
                        nxt.append(p)
            frontier = nxt
        modules.append({p: [reward * gamma ** dist[env.model(p, a)] if env.model(p, a) in dist
                            else 0.0 for a in range(4)] for p in range(cells)})
    return modules


def exact_learner(kind: str, env: MultiGoalGridEnv):
    """A greedy, non-learning ``kind`` learner holding exact modules and the true model."""
    learner = make_learner(kind, env, p=1.0, alpha=1e-12)
    learner.reset(np.random.default_rng(0))
    learner.modules = exact_modules(env)
    learner.model = {(p, a): env.model(p, a) for p in range(env.width * env.height)
                     for a in range(4)}
    learner.goal_states = [{p: r for p in cells}
                           for cells, r in zip(env.goal_cells, env.goal_rewards)]
    return learner


def conjunctive_fractions(learner, env: MultiGoalGridEnv) -> dict[int, float]:
    """Return / optimal return of ``learner``'s greedy policy on the conjunctive task, per
    start cell (cells that are not goals)."""
    optimal = env.conjunctive_values(GAMMA)
    everything = tuple(1 for _ in env.goal_names)
    cells = [p for p in range(env.width * env.height)
             if not any(p in c for c in env.goal_cells)]
    return {p: _conjunctive(learner, p) / optimal[(p, everything)] for p in cells}


def cluster(seeds: int = 5, train_steps: int = 30_000,
            learners: tuple[str, ...] = ("nearest_neighbour", "greatest_mass", "lann")
            ) -> dict[str, Any]:
    """Fraction of the optimal conjunctive return, per merging strategy, from every cell."""
    probe = MultiGoalGridEnv(layout="cluster", width=12, height=7)
    optimal = probe.conjunctive_values(GAMMA)
    everything = tuple(1 for _ in probe.goal_names)
    cells = [p for p in range(probe.width * probe.height)
             if not any(p in c for c in probe.goal_cells)]
    out = {k: np.zeros((seeds, len(cells))) for k in learners}
    start = probe.start
    first_moves = {k: [] for k in learners}
    for seed in range(seeds):
        # learn the goal modules by random exploration (off-policy Q, shared by all strategies)
        env = MultiGoalGridEnv(layout="cluster", width=12, height=7, start=None,
                               activation_prob=0.1, initial_active="random",
                               max_steps=train_steps)
        teacher = make_learner("nearest_neighbour", env, p=0.0)
        teacher.reset(np.random.default_rng([seed, 13]))
        obs, info = env.reset(seed=seed)
        shares = info["goal_signals"]
        for _t in range(train_steps):
            action = ("north", "east", "south", "west").index(
                teacher.choose(observation(env, obs, shares)))
            obs, reward, _term, _trunc, info = env.step(action)
            shares = info["goal_signals"]
        teacher.release()
        state = teacher.state_dict()
        for kind in learners:
            learner = make_learner(kind, env, p=1.0, alpha=1e-12)
            learner.reset(np.random.default_rng([seed, 17]))
            learner.load_state_dict(state)
            for j, cell in enumerate(cells):
                ret = _conjunctive(learner, cell)
                out[kind][seed, j] = ret / optimal[(cell, everything)]
                if cell == start:
                    first_moves[kind].append(ret / optimal[(cell, everything)])
    exact = {}
    for kind in learners:
        fractions = conjunctive_fractions(exact_learner(kind, probe), probe)
        exact[kind] = (float(np.mean(list(fractions.values()))), fractions[start])
    return {"fraction": out, "at_start": first_moves, "cells": len(cells), "exact": exact}


def _conjunctive(learner, cell: int, cap: int = 60) -> float:
    env = MultiGoalGridEnv(layout="cluster", width=12, height=7, start=_xy(cell, 12),
                           activation_prob=0.0, initial_active="all", terminate_when_done=True,
                           max_steps=cap)
    obs, info = env.reset(seed=0)
    shares = info["goal_rewards"]
    total, discount = 0.0, 1.0
    learner.release()
    while True:
        action = ("north", "east", "south", "west").index(
            learner.choose(observation(env, obs, shares)))
        obs, reward, term, trunc, info = env.step(action)
        shares = info["goal_signals"]
        total += discount * reward
        discount *= GAMMA
        if term or trunc:
            break
    learner.release()
    return total


def _xy(pos: int, width: int) -> list[int]:
    return [pos % width, pos // width]


def run(seeds: int = 5, steps: int = 120_000, window: int = 6_000, out: Path | None = None,
        cluster_steps: int = 30_000) -> dict[str, Any]:
    """Both measurements, with the table and figures when ``out`` is given.

    Two goals (Fig. 3) run ``steps`` steps so that the monolithic learner gets to its
    asymptote (LANN, the costly one, is left out there); four goals run a quarter of that, with
    every learner, for the early-learning comparison.
    """
    taken2: dict[str, list[float]] = {}
    taken4: dict[str, list[float]] = {}
    curves2 = learning_curves(seeds, steps, window, goals=2,
                              learners=("monolithic", "nearest_neighbour", "greatest_mass",
                                        "hybrid"), taken=taken2)
    curves4 = learning_curves(seeds, steps // 4, window // 4, goals=4, taken=taken4)
    merging = cluster(seeds, cluster_steps)
    result = {"curves2": curves2, "curves4": curves4, "cluster": merging,
              "taken": {"curves2": taken2, "curves4": taken4},
              "window": {"curves2": window, "curves4": window // 4}}
    if out is not None:
        _report(result, out, seeds, steps)
    return result


def _steps_to_reach(curve: np.ndarray, level: float) -> int | None:
    above = np.nonzero(curve.mean(axis=0) >= level)[0]
    return int(above[0]) if len(above) else None


def _report(result, out: Path, seeds: int, steps: int) -> None:
    fig, axes = figure(1, 2)
    for ax, key, n in ((axes[0, 0], "curves2", 2), (axes[0, 1], "curves4", 4)):
        window = result["window"][key]
        for kind, curve in result[key].items():
            m, h = mean_ci(curve)
            x = (np.arange(len(m)) + 0.5) * window
            ax.plot(x, m, label=LABELS[kind], color=COLOURS[kind])
            ax.fill_between(x, m - h, m + h, alpha=0.15, color=COLOURS[kind])
        ax.set(xlabel="step", ylabel=f"reward per step (windows of {window})",
               title=f"Multi-goal grid, {n} goals, {seeds} seeds (mean, 95% CI)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    save(fig, out, "multigoal_learning.png")

    merging = result["cluster"]
    fig, axes = figure(1, 1)
    kinds = list(merging["fraction"])
    data = [merging["fraction"][k].ravel() for k in kinds]
    axes[0, 0].boxplot(data, tick_labels=[LABELS[k].replace("modular, ", "") for k in kinds],
                       showmeans=True)
    axes[0, 0].set(ylabel="conjunctive return / optimal",
                   title=f"Cluster of small goals: every start cell, {seeds} seeds "
                         f"(triangles: means)")
    axes[0, 0].grid(alpha=0.3)
    save(fig, out, "multigoal_cluster.png")

    rows = []
    for key, n in (("curves2", 2), ("curves4", 4)):
        window = result["window"][key]
        for kind, curve in result[key].items():
            final = curve[:, -3:].mean()
            reach = _steps_to_reach(curve, 0.95 * result[key]["monolithic"][:, -3:].mean())
            rows.append([n, LABELS[kind], window, float(curve[:, 0].mean()),
                         float(curve[:, 1].mean()), float(final), float(curve[:, -3:].std()),
                         "never" if reach is None else (reach + 1) * window])
    text = (f"# Multiple goal tasks (P3 §4)\n\n"
            f"Command: `python -m ethogram_reinforcement.experiments multigoal --seeds {seeds} "
            f"--steps {steps}`\n\n"
            f"## Learning curves (Fig. 3 grid, 8 x 8; Bernoulli activation p = 0.05)\n\n"
            f"Reward per step while learning (exploration p = 0.9 included). Two goals (food, "
            f"water) for {steps} steps; four goals (two more, worth 1 each) for {steps // 4} "
            f"steps. 'window 1', 'window 2' = the first two windows; 'final' = the last three "
            f"windows (mean, sd over seeds and windows); 'reaches' = steps until the seed-mean "
            f"curve first reaches 95 % of the monolithic learner's final level.\n\n")
    text += markdown_table(["goals", "learner", "window", "window 1", "window 2", "final",
                            "final sd", "reaches 95 % of monolithic final"], rows)
    shares = []
    for key, n in (("curves2", 2), ("curves4", 4)):
        taken = result["taken"][key]
        if taken.get("all"):
            shares.append([n, float(np.mean(taken["first"])), float(np.mean(taken["all"]))])
    if shares:
        text += ("\nThe hybrid's share of decisions that went to the monolithic proposal (its "
                 "estimate was higher than Q_nn's):\n\n")
        text += markdown_table(["goals", "first window", "whole run"], shares)
    text += ("\n## Merging strategies on a cluster of small goals (12 x 7 grid, gamma = 0.9)\n\n"
             "Conjunctive task (every goal active, no new activations) from every free cell, "
             "with the same learned goal modules for every strategy; return as a fraction of "
             "the optimal return. 'at start' = from the layout's start cell, between the big "
             "goal and the cluster, where the strategies disagree.\n\n")
    mrows = []
    for k in kinds:
        frac = merging["fraction"][k]
        mrows.append([LABELS[k], float(frac.mean()), float(np.median(frac)),
                      float((frac > 0.999).mean()), float(np.mean(merging["at_start"][k]))])
    text += markdown_table(["strategy", "mean fraction", "median", "optimal starts",
                            "at start"], mrows)
    text += ("\nThe same with *exact* goal modules (Q_i = c_i gamma^d) and the true model, "
             "which isolates the merging from the learning:\n\n")
    text += markdown_table(["strategy", "mean fraction", "at start"],
                           [[LABELS[k], v[0], v[1]] for k, v in merging["exact"].items()])
    write(out, "multigoal.md", text)
