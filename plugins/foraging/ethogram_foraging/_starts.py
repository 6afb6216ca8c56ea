"""Start poses for the robots of a foraging scene: allocated per arena, never overlapping.

An arena names start poses (``[[starts]]``); a robot takes, in this order, the pose named
after it (``mine_0``), else the next unused pose named after its body (``pioneer_0``,
``pioneer_1``...), counted over the whole arena rather than per robot group — two groups of
Pioneers must not both start on ``pioneer_0``. Robots left without a named pose start at a
random free place drawn at every reset.

A named pose is checked against the robot that takes it: its footprint must not overlap an
obstacle, a block or another robot's footprint. The test uses each body's *inscribed* radius
(the largest circle inside its footprint), so it never rejects a layout whose footprints
merely come close, and always catches one robot standing in another or in a box.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from ethogram import Pose

__all__ = ["allocate_starts", "inscribed_radius"]


def inscribed_radius(body: Any) -> float:
    """Radius of the largest circle about the body's centre inside its footprint, metres."""
    points = [tuple(map(float, p)) for p in getattr(body, "footprint", ()) or ()]
    if len(points) < 3:
        return float(body.radius)
    nearest = math.inf
    for (x0, y0), (x1, y1) in zip(points, points[1:] + points[:1], strict=True):
        length = math.hypot(x1 - x0, y1 - y0)
        if length > 0:
            nearest = min(nearest, abs(x0 * y1 - x1 * y0) / length)
    return min(nearest, float(body.radius))


def _distance_to_shape(shape: Any, x: float, y: float) -> float:
    """Distance from ``(x, y)`` to a convex shape (0 inside)."""
    if shape.contains(x, y):
        return 0.0
    vertices = shape.vertices()
    best = math.inf
    for (x0, y0), (x1, y1) in zip(vertices, vertices[1:] + vertices[:1], strict=True):
        dx, dy = x1 - x0, y1 - y0
        length2 = dx * dx + dy * dy
        t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((x - x0) * dx + (y - y0) * dy) / length2))
        best = min(best, math.hypot(x - (x0 + t * dx), y - (y0 + t * dy)))
    return best


def allocate_starts(arena: Any, agents: Sequence[str], bodies: Sequence[str],
                    instances: Sequence[Any]) -> dict[str, Pose]:
    """The named start pose of each agent that gets one (see the module docstring).

    Args:
        arena: the :class:`~ethogram_world2d.Arena`.
        agents: agent names, in order.
        bodies: each agent's body registry name.
        instances: each agent's body (for its footprint).

    Raises:
        ValueError: a named pose puts a robot in an obstacle, a block or another robot.
    """
    names = {s.name: s for s in arena.starts}
    taken: dict[str, str] = {}  # start name -> agent
    chosen: dict[str, str] = {}  # agent -> start name
    for agent in agents:
        if agent in names:
            taken[agent] = agent
            chosen[agent] = agent
    counters: dict[str, int] = {}
    for agent, body in zip(agents, bodies, strict=True):
        if agent in chosen:
            continue
        k = counters.get(body, 0)
        while f"{body}_{k}" in taken:
            k += 1
        name = f"{body}_{k}"
        counters[body] = k + 1
        if name in names:
            taken[name] = agent
            chosen[agent] = name
    poses = {a: Pose(names[n].x, names[n].y, names[n].theta) for a, n in chosen.items()}
    _check(arena, poses, chosen, dict(zip(agents, instances, strict=True)))
    return poses


def _check(arena: Any, poses: dict[str, Pose], chosen: dict[str, str],
           bodies: dict[str, Any]) -> None:
    where = f"arena {arena.name!r}"
    placed = list(poses.items())
    for k, (agent, pose) in enumerate(placed):
        r = inscribed_radius(bodies[agent])
        label = f"{agent} (start pose {chosen[agent]!r} at ({pose.x:g}, {pose.y:g}))"
        for family, items in (("obstacle", arena.obstacles), ("block", arena.blocks)):
            for item in items:
                if _distance_to_shape(item.shape, pose.x, pose.y) < r:
                    raise ValueError(f"robots: {where}: {label} overlaps {family} "
                                     f"{item.name!r}; move the start pose or the {family}")
        for other, opose in placed[k + 1:]:
            gap = r + inscribed_radius(bodies[other])
            if math.hypot(pose.x - opose.x, pose.y - opose.y) < gap:
                raise ValueError(f"robots: {where}: {label} overlaps {other} (start pose "
                                 f"{chosen[other]!r}); move one of the start poses")
