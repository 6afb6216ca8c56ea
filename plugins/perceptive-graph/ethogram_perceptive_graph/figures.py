"""Figures in the manner of P1: Fig. 7 (the goal-reaching paths), Fig. 8 (failure-free steps
per trial), Fig. 9 (against nodes), and a drawing of one agent's perceptive graph for people
without Graphviz.

Matplotlib is imported inside each function (headless ``Agg`` backend), so importing this
module costs nothing.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ethogram_perceptive_graph.graph import P_ERR, PerceptiveGraph

__all__ = ["plot_goal_paths", "plot_learning_curves", "plot_steps_vs_nodes", "draw_graph"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_learning_curves(attempts: Sequence[Sequence[Mapping[str, Any]]], path: str | Path, *,
                         agent: str, criterion: int, line: str = "success") -> Path:
    """P1 Fig. 8: consecutive learning steps without failure, per trial, one line per attempt.

    Args:
        attempts: per attempt, its trials (each with ``steps``).
        path: the PNG to write.
        agent: the trained agent's name, for the title.
        criterion: the success criterion (drawn as a dashed line).
        line: what the dashed line is (``"success"``, or ``"time-out"`` for the goal stage).
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4), dpi=120)
    for i, trials in enumerate(attempts):
        ax.plot(range(1, len(trials) + 1), [max(t["steps"], 1) for t in trials], lw=1,
                marker=".", ms=3, label=f"attempt {i + 1}" if len(attempts) <= 10 else None)
    ax.axhline(criterion, color="k", ls="--", lw=0.8, label=f"{line}: {criterion:,} steps")
    ax.set_yscale("log")
    ax.set_xlabel("trial")
    ax.set_ylabel("consecutive learning steps without failure")
    ax.set_title(f"{agent}: failure-free steps per trial (cf. P1 Fig. 8)")
    return _finish(plt, fig, ax, path)


def _finish(plt: Any, fig: Any, ax: Any, path: str | Path) -> Path:
    """Legend, grid, layout; save to ``path`` and close the figure."""
    ax.legend(fontsize=6, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def plot_goal_paths(paths: Mapping[Any, Sequence[Sequence[float]]], arena: str,
                    path: str | Path) -> Path:
    """P1 Fig. 7: the path of each attempt's goal-reaching trial, drawn on the arena.

    Args:
        paths: per attempt (its label, e.g. the seed), the robot's ``[x, y]`` points.
        arena: the registered arena the trials ran in (walls, obstacles, goal, starts drawn).
        path: the PNG to write.
    """
    from ethogram_world2d import Arena

    plt = _pyplot()
    from matplotlib.patches import Circle, Polygon, Rectangle

    world = Arena.named(arena)
    fig, ax = plt.subplots(figsize=(5.2, 5.2 * world.height / world.width + 0.4), dpi=120)
    grey = "#7f7f7f"

    def patch(shape: Any, **style: Any) -> Any:
        if shape.kind == "circle":
            return Circle((shape.x, shape.y), shape.radius, **style)
        return Polygon(shape.vertices(), closed=True, **style)

    for region in world.regions:
        ax.add_patch(patch(region.shape, fc="#ffd54f" if region.kind == "goal" else "#ddd",
                           ec="none", zorder=0))
    for obstacle in world.obstacles:
        ax.add_patch(patch(obstacle.shape, fc=grey, ec="none", zorder=1))
    if world.walls:
        ax.add_patch(Rectangle((0, 0), world.width, world.height, fill=False, ec="#5d4037",
                               lw=2.5, zorder=1))
    for k, (label, points) in enumerate(paths.items()):
        xs = [p[0] for p in points]
        ys = [p[1] for p in points]
        ax.plot(xs, ys, lw=1, alpha=0.85, zorder=2, label=f"seed {label}" if len(paths) <= 10
                else None)
        ax.plot(xs[-1:], ys[-1:], marker="o", ms=3, color=ax.lines[-1].get_color(), zorder=3)
    firsts = {tuple(points[0]) for points in paths.values() if points}
    for x, y in firsts:  # where the trials started
        ax.plot([x], [y], marker="s", ms=5, color="k", zorder=3)
    ax.set_xlim(0, world.width)
    ax.set_ylim(0, world.height)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"goal-reaching trials in {arena} (cf. P1 Fig. 7)")
    return _finish(plt, fig, ax, path)


def plot_steps_vs_nodes(attempts: Sequence[Sequence[Mapping[str, Any]]], path: str | Path, *,
                        agent: str, max_nodes: int | None = None) -> Path:
    """P1 Fig. 9: failure-free steps of each trial against the graph's node count at its end."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4), dpi=120)
    for i, trials in enumerate(attempts):
        ax.scatter([t["nodes"] for t in trials], [max(t["steps"], 1) for t in trials], s=8,
                   label=f"attempt {i + 1}" if len(attempts) <= 10 else None)
    if max_nodes is not None:
        ax.axvline(max_nodes, color="k", ls=":", lw=0.8, label=f"maximum: {max_nodes} nodes")
    ax.set_yscale("log")
    ax.set_xlabel("nodes in the perceptive graph")
    ax.set_ylabel("consecutive learning steps without failure")
    ax.set_title(f"{agent}: trial length against graph size (cf. P1 Fig. 9)")
    return _finish(plt, fig, ax, path)


def draw_graph(graph: PerceptiveGraph, path: str | Path, *, choices: Sequence[str],
               title: str = "", label: Any = None, states: int | None = None) -> Path:
    """Draw a (small) perceptive graph: states in a column, choices beside, P_err at the end.

    Green = quality 1, red = quality 0; solid arrows are experienced transitions. With
    ``states``, only the first ``states`` perceptive states (in creation order) and the arcs
    among them (and to P_err) are drawn.
    """
    plt = _pyplot()
    n = graph.n_choices
    states = len(graph.states) if states is None else min(states, len(graph.states))
    fig, ax = plt.subplots(figsize=(8, max(2.5, 0.9 * states + 1)), dpi=90)
    pos_p = {p: (0.0, -p) for p in range(states)}
    pos_b = {p * n + k: (1.2 + 1.1 * k, -p - 0.25 * (k - (n - 1) / 2)) for p in range(states)
             for k in range(n)}
    perr = (1.6 + 1.1 * n, -(states - 1) / 2)

    def colour(q: int) -> str:
        return "#2e7d32" if q else "#c62828"

    for b, successors in enumerate(graph.b_successors[:states * n]):
        x0, y0 = pos_b[b]
        for s in successors:
            if s != P_ERR and s >= states:
                continue
            x1, y1 = perr if s == P_ERR else pos_p[s]
            ax.annotate("", (x1, y1), (x0, y0),
                        arrowprops={"arrowstyle": "->", "color": "#555", "lw": 0.8,
                                    "connectionstyle": "arc3,rad=0.25"})
    for p, (x, y) in pos_p.items():
        text = label(graph.states[p]) if label else str(graph.states[p])
        ax.text(x, y, f"{text}\nq={'+' if graph.p_quality[p] else '-'}", ha="center",
                va="center", fontsize=7, bbox={"boxstyle": "round", "fc": "white",
                                               "ec": colour(graph.p_quality[p])})
    for b, (x, y) in pos_b.items():
        x0, y0 = pos_p[b // n]
        ax.plot([x0 + 0.45, x], [y0, y], ls=":", color="#999", lw=0.6)
        ax.text(x, y, f"{choices[b % n]}\nq={'+' if graph.b_quality[b] else '-'}",
                ha="center", va="center", fontsize=6,
                bbox={"boxstyle": "square", "fc": "white", "ec": colour(graph.b_quality[b])})
    ax.text(*perr, "P_err\nq=-", ha="center", va="center", fontsize=8,
            bbox={"boxstyle": "round4", "fc": "#ffebee", "ec": "#c62828"})
    ax.set_xlim(-0.8, perr[0] + 0.8)
    ax.set_ylim(-states + 0.3, 0.8)
    ax.axis("off")
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path
