"""Social learning: learning time against state-space size (P3 §5).

The grid world's start (1, 1) and goal (4, 4) are fixed — the optimal solution is always 6
steps — while the grid grows from ``sizes[0]`` to ``sizes[-1]`` cells a side. Learners:

* ``q``: plain Q-learning;
* ``lec``: Learning with an External Critic (the env's mentor judges every action);
* ``lbw_peers``: Learning By Watching ``peers`` equally naive peers, each learning the same
  task in its own copy of the grid and watching all the others;
* ``lbw_expert``: Learning By Watching an expert, who demonstrates one episode before each of
  the learner's own trials;
* ``lbw_expert_backward``: the same demonstrations, learnt from last transition first — a
  test of why watching an expert does not decouple with forward 1-step updates (each
  demonstration then carries the goal's value back only one step);
* ``lec_noisy`` / ``lbw_expert_noisy``: the same with a critic wrong 20 % of the time / 20 %
  of watched actions misinterpreted ("robust ... with respect to interpretation noise").

Learning time = the learner's own environment steps until, after a trial, its greedy policy
walks the optimal path from the start (checked with ties broken by the lowest action index);
a run that does not get there within ``max_trials`` trials counts its steps so far.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ethogram_reinforcement.envs.gridworld import GridWorldEnv
from ethogram_reinforcement.experiments._common import figure, markdown_table, mean_ci, save, write
from ethogram_reinforcement.qlearning import QLearner
from ethogram_reinforcement.social import ExternalCriticQ, WatchingQ

__all__ = ["LEARNERS", "learning_time", "run"]

LEARNERS = ("q", "lec", "lbw_peers", "lbw_expert", "lbw_expert_backward", "lec_noisy",
            "lbw_expert_noisy")
ACTIONS = ("north", "east", "south", "west")
NOISE = 0.2


def _greedy_solves(learner, env: GridWorldEnv) -> bool:
    pos = env.start
    for _ in range(env.optimal_length):
        row = learner.q.get(pos)
        if row is None:
            return False
        pos = env.model(pos, row.index(max(row)))
    return pos == env.goal


def _trial(env, learner, seed, obs_extra=None, log=None) -> int:
    """One trial of ``learner``; returns its steps. ``log`` collects transitions for watchers."""
    pos, info = env.reset(seed=seed)
    steps = 0
    while True:
        obs = {"state": pos, "critic": info["critic"]} if steps else {"state": pos}
        if obs_extra is not None:
            obs["watched"] = obs_extra()
        a = ACTIONS.index(learner.choose(obs))
        nxt, r, term, trunc, info = env.step(a)
        if log is not None:
            log.append(({"state": pos}, ACTIONS[a], r, {"state": nxt}, term))
        learner.feedback(r)
        steps += 1
        pos = nxt
        if term or trunc:
            break
    learner.end_trial({"success": float(term), "cycles": float(steps)})
    return steps


def learning_time(kind: str, size: int, seed: int, max_trials: int = 400, peers: int = 4
                  ) -> tuple[int, int]:
    """(own steps, trials) until the greedy policy is optimal."""
    noisy = kind.endswith("_noisy")
    env = GridWorldEnv(size=size, critic_noise=NOISE if kind == "lec_noisy" else 0.0)
    rng = np.random.default_rng([seed, size, LEARNERS.index(kind)])
    if kind in ("lec", "lec_noisy"):
        learner = ExternalCriticQ()
    elif kind.startswith("lbw"):
        learner = WatchingQ(interpretation_noise=NOISE if noisy else 0.0)
    else:
        learner = QLearner()
    learner.bind(ACTIONS)
    learner.reset(rng)
    total = 0
    if kind == "lbw_peers":
        return _peers(size, seed, rng, learner, max_trials, peers)
    for trial in range(max_trials):
        if kind.startswith("lbw_expert"):
            demo = _demonstration(env)
            for item in (reversed(demo) if kind == "lbw_expert_backward" else demo):
                learner.watch(*item)
        total += _trial(env, learner, seed * 1_000_003 + trial)
        if _greedy_solves(learner, env):
            return total, trial + 1
    return total, max_trials


def _demonstration(env: GridWorldEnv) -> list[tuple]:
    pos = env.start
    out = []
    while pos != env.goal:
        a = env.expert_action(pos)
        nxt = env.model(pos, a)
        out.append(({"state": pos}, ACTIONS[a], 1.0 if nxt == env.goal else 0.0,
                    {"state": nxt}, nxt == env.goal))
        pos = nxt
    return out


def _peers(size, seed, rng, learner, max_trials, peers) -> tuple[int, int]:
    """``peers`` naive LBW agents learning side by side, each in its own grid, all watching."""
    agents = [learner] + [WatchingQ() for _ in range(peers - 1)]
    for agent, child in zip(agents[1:], rng.spawn(peers - 1)):
        agent.bind(ACTIONS)
        agent.reset(child)
    envs = [GridWorldEnv(size=size) for _ in agents]
    positions = [e.reset(seed=seed)[0] for e in envs]
    seen: list[list[tuple]] = [[] for _ in agents]
    own = trials = 0
    while trials < max_trials:
        for i, (agent, env) in enumerate(zip(agents, envs)):
            obs = {"state": positions[i], "watched": seen[i]}
            a = ACTIONS.index(agent.choose(obs))
            seen[i] = []
            nxt, r, term, trunc, _info = env.step(a)
            agent.feedback(r)
            item = ({"state": positions[i]}, ACTIONS[a], r, {"state": nxt}, term)
            for j in range(len(agents)):
                if j != i:
                    seen[j].append(item)
            positions[i] = nxt
            if i == 0:
                own += 1
            if term or trunc:
                agent.end_trial({"success": float(term)})
                positions[i] = env.reset(seed=seed)[0]
                if i == 0:
                    trials += 1
                    if _greedy_solves(learner, env):
                        return own, trials
    return own, trials


def run(seeds: int = 20, sizes: tuple[int, ...] = (6, 10, 14, 18, 22, 30), out: Path | None = None,
        learners: tuple[str, ...] = LEARNERS, max_trials: int = 400) -> dict[str, Any]:
    """Learning time per learner and size: arrays (seeds, sizes) of steps and trials."""
    steps = {k: np.zeros((seeds, len(sizes))) for k in learners}
    trials = {k: np.zeros((seeds, len(sizes))) for k in learners}
    for kind in learners:
        for j, size in enumerate(sizes):
            for seed in range(seeds):
                steps[kind][seed, j], trials[kind][seed, j] = learning_time(
                    kind, size, seed, max_trials)
    result = {"sizes": list(sizes), "steps": steps, "trials": trials, "max_trials": max_trials}
    if out is not None:
        _report(result, out, seeds)
    return result


def _slope(sizes, values) -> float:
    """Exponent b of steps ~ (state-space size)^b, least squares in log-log."""
    x = np.log(np.asarray(sizes, dtype=float) ** 2)
    y = np.log(np.maximum(np.asarray(values, dtype=float), 1.0))
    return float(np.polyfit(x, y, 1)[0])


def _report(result, out: Path, seeds: int) -> None:
    sizes = result["sizes"]
    cells = [s * s for s in sizes]
    fig, axes = figure(1, 1, width=8.4)
    ax = axes[0, 0]
    for kind, data in result["steps"].items():
        m, h = mean_ci(data)
        ax.errorbar(cells, m, yerr=h, marker="o", capsize=3, label=kind)
    ax.set(xscale="log", yscale="log", xlabel="state-space size (cells)",
           ylabel="learner's own steps until its greedy path is optimal",
           title=f"Social learning, optimal path 6 steps, {seeds} seeds (mean, 95% CI)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, out, "social.png")
    rows, mean_rows = [], []
    for kind, data in result["steps"].items():
        medians = np.median(data, axis=0)
        means = data.mean(axis=0)
        capped = int((result["trials"][kind] >= result["max_trials"]).sum())
        rows.append([kind] + [float(v) for v in medians] + [_slope(sizes, medians), capped])
        mean_rows.append([kind] + [float(v) for v in means] + [_slope(sizes, means)])
    text = (f"# Social learning: learning time against state-space size (P3 §5)\n\n"
            f"Command: `python -m ethogram_reinforcement.experiments social --seeds {seeds}`\n\n"
            f"Grid world, start (1, 1), goal (4, 4): the optimal solution is 6 steps at every "
            f"size. Entries: the learner's own steps until its greedy policy follows an "
            f"optimal path (median over {seeds} seeds: plain Q's times are heavy-tailed; "
            f"means below). 'exponent' = b in steps ~ cells^b "
            f"(log-log fit); b near 0 means learning time does not depend on the size of the "
            f"state space. 'capped' = runs that had not learned within "
            f"{result['max_trials']} trials.\n\n")
    header = ["learner"] + [f"{s}x{s} ({c})" for s, c in zip(sizes, cells)]
    text += markdown_table(header + ["exponent", "capped"], rows)
    text += "\nMeans:\n\n" + markdown_table(header + ["exponent"], mean_rows)
    write(out, "social.md", text)
