"""Perceptual aliasing: plain Q against the Lion algorithm on block stacking (P3 §3.3–3.7).

Three learners act through the same attention marker in ``BlockStacking-v0`` (3 blocks, goal
blue on green; 10 start worlds):

* ``q``: plain 1-step Q over the aliased internal states, perceptual and overt actions alike
  (what P3 §3.3 says "does not stabilize");
* ``q_cycles``: the Lion's perceptual/overt cycles with a plain 1-step update of the decision
  taken (no suppression) — isolates what suppression does;
* ``lion``: the Lion algorithm.

Every ``eval_every`` trials the greedy policy (p = p' = 1, learning on a throw-away copy) is
run from every start world and initial attention (30 episodes); the measure is the excess of
overt steps over the optimal number (breadth-first search on the true world), and whether
each start is solved optimally. Training trials are capped at ``max_steps`` actions.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ethogram_reinforcement.envs.blocks import BlockStackingEnv
from ethogram_reinforcement.experiments._common import figure, markdown_table, mean_ci, save, write
from ethogram_reinforcement.lion import PERCEPTUAL_CYCLE, LionLearner
from ethogram_reinforcement.qlearning import QLearner

__all__ = ["run", "make_learner", "evaluate", "LEARNERS"]

LEARNERS = ("q", "q_cycles", "lion")
#: overt steps after which an evaluation episode counts as failed
EVAL_CAP = 30


def make_learner(kind: str, env: BlockStackingEnv, *, greedy: bool = False, **params: Any):
    """A learner of ``kind`` bound to the env's actions."""
    p = {"p": 1.0} if greedy else {}
    if kind == "q":
        learner = QLearner(**p, **params)
    else:
        if greedy:
            p["p_perceptual"] = 1.0
        learner = LionLearner(perceptual=list(env.perceptual_actions),
                              suppress=(kind == "lion"), **p, **params)
    learner.bind(env.action_names)
    return learner


def episode(env: BlockStackingEnv, learner, index: dict[str, int], seed: int | None,
            options: dict | None = None, cap: int | None = None) -> tuple[bool, int, int]:
    """One trial; returns (solved, overt steps, all steps)."""
    obs, _info = env.reset(seed=seed, options=options)
    overt = steps = 0
    term = False
    while True:
        obs, r, term, trunc, info = env.step(index[learner.choose({"state": obs})])
        steps += 1
        overt += not info["perceptual"]
        learner.feedback(r)
        if term or trunc or (cap is not None and overt >= cap):
            break
    learner.end_trial({"success": float(term), "cycles": float(steps)})
    return term, overt, steps


def evaluate(kind: str, learner, seed: int) -> tuple[float, float]:
    """Greedy policy from every start world and attention: (mean excess overt steps, solved
    optimally fraction)."""
    env = BlockStackingEnv()
    probe = make_learner(kind, env, greedy=True, alpha=learner.alpha, gamma=learner.gamma)
    probe.reset(np.random.default_rng(seed))
    probe.load_state_dict(learner.state_dict())
    probe.p = 1.0
    if hasattr(probe, "p_perceptual"):
        probe.p_perceptual = 1.0
    index = {n: i for i, n in enumerate(env.action_names)}
    excess, optimal = [], 0
    for world in env.starts:
        best = env.optimal_overt_steps(world)
        for attention in range(env.n):
            # reset puts the marker at random; re-aim it with a look (perceptual, free)
            env.reset(seed=seed, options={"world": world})
            env._attention = attention
            solved, overt, _steps = _continue(env, probe, index)
            extra = (overt - best) if solved else EVAL_CAP
            excess.append(extra)
            optimal += solved and overt == best
    return float(np.mean(excess)), optimal / len(excess)


def _continue(env, learner, index):
    obs = env._obs()
    overt = steps = 0
    term = False
    while overt < EVAL_CAP and steps < 5 * EVAL_CAP * (PERCEPTUAL_CYCLE + 1):
        obs, r, term, trunc, info = env.step(index[learner.choose({"state": obs})])
        steps += 1
        overt += not info["perceptual"]
        learner.feedback(r)
        if term:
            break
    learner.end_trial({"success": float(term)})
    return term, overt, steps


def run(seeds: int = 5, trials: int = 600, eval_every: int = 25, max_steps: int = 400,
        out: Path | None = None, learners: tuple[str, ...] = LEARNERS) -> dict[str, Any]:
    """Train every learner on ``seeds`` seeds; return the evaluation curves."""
    points = list(range(0, trials + 1, eval_every))
    curves = {k: np.zeros((seeds, len(points))) for k in learners}
    solved = {k: np.zeros((seeds, len(points))) for k in learners}
    train_steps = {k: np.zeros(seeds) for k in learners}
    for kind in learners:
        for seed in range(seeds):
            env = BlockStackingEnv(max_steps=max_steps)
            learner = make_learner(kind, env)
            learner.reset(np.random.default_rng([seed, 7]))
            index = {n: i for i, n in enumerate(env.action_names)}
            for t in range(trials + 1):
                if t % eval_every == 0:
                    j = t // eval_every
                    curves[kind][seed, j], solved[kind][seed, j] = evaluate(kind, learner, seed)
                if t < trials:
                    _ok, _overt, steps = episode(env, learner, index, seed=seed * 100_003 + t)
                    train_steps[kind][seed] += steps
    result = {"points": points, "excess": curves, "optimal": solved, "train_steps": train_steps}
    if out is not None:
        _report(result, out, seeds, trials)
    return result


def _report(result: dict[str, Any], out: Path, seeds: int, trials: int) -> None:
    points = result["points"]
    fig, axes = figure(1, 2)
    labels = {"q": "plain Q (flat, aliased states)", "q_cycles": "cycles, no suppression",
              "lion": "Lion"}
    for kind, curve in result["excess"].items():
        m, h = mean_ci(curve)
        axes[0, 0].plot(points, m, label=labels[kind])
        axes[0, 0].fill_between(points, m - h, m + h, alpha=0.2)
        m, h = mean_ci(result["optimal"][kind])
        axes[0, 1].plot(points, m, label=labels[kind])
        axes[0, 1].fill_between(points, m - h, m + h, alpha=0.2)
    axes[0, 0].set_yscale("symlog", linthresh=1.0)
    axes[0, 0].set(xlabel="training trial", ylabel="excess overt steps to goal (greedy)",
                   title=f"Block stacking, {seeds} seeds (mean, 95% CI)", ylim=(0, EVAL_CAP))
    axes[0, 1].set(xlabel="training trial", ylabel="fraction of starts solved optimally",
                   title="Greedy policy from all 30 start situations", ylim=(-0.02, 1.02))
    for ax in axes[0]:
        ax.legend()
        ax.grid(alpha=0.3)
    save(fig, out, "aliasing.png")
    rows = []
    tail = max(1, len(points) // 4)
    for kind in result["excess"]:
        ex, opt = result["excess"][kind], result["optimal"][kind]
        final_opt = opt[:, -1]
        rows.append([kind, float(ex[:, -tail:].mean()), float(ex[:, -tail:].std()),
                     float(final_opt.mean()), int((final_opt == 1.0).sum()),
                     float(_stability(opt)), float(result["train_steps"][kind].mean())])
    text = (f"# Perceptual aliasing: block stacking (P3 §3.3–3.7)\n\n"
            f"Command: `python -m ethogram_reinforcement.experiments aliasing --seeds {seeds} "
            f"--trials {trials}`\n\n"
            f"Greedy policy evaluated from all 10 start worlds x 3 initial attentions; "
            f"excess = overt steps beyond the optimum (failure within {EVAL_CAP} overt steps "
            f"counts {EVAL_CAP}). 'last quarter' = mean over the last quarter of the "
            f"evaluation points; 'flips' = mean number of times per seed the policy switched "
            f"between optimal and not optimal over the evaluations.\n\n")
    text += markdown_table(
        ["learner", "excess, last quarter", "sd", "solved optimally (final)",
         f"seeds fully optimal (of {seeds})", "flips", "training actions"], rows)
    write(out, "aliasing.md", text)


def _stability(optimal: np.ndarray) -> float:
    full = optimal == 1.0
    return float(np.mean(np.abs(np.diff(full.astype(int), axis=1)).sum(axis=1)))
