"""The swarm arena family: square arenas of any size with scattered obstacles, several homes
and many blocks, generated from five numbers.

Why generated: a 100 m arena with 300 obstacles and 2,000 blocks is not written by hand, and a
family is only a family if each member is the same recipe at another size. The catalogue
(``ethogram-arenas``) ships members as plain TOML data files, each made by this module; its
header names the parameters, and a test regenerates every shipped member and compares the
text. Make another member with::

    python -m ethogram_world2d.swarm --side 20 --homes 4 --blocks 80 > swarm-20.toml

The recipe: ``homes`` (a square number) home discs at the centres of a ``sqrt(homes)`` x
``sqrt(homes)`` split of the square, each with a ``home`` landmark a camera sees; obstacles
(boxes and discs, 0.3 - 1.2 m across) drawn until they cover ``obstacle_density`` of the floor,
none within a metre of a home or of another obstacle; ``blocks`` blocks at free places
(:func:`ethogram_world2d.placement.free_poses`) outside the homes. No start poses: robots are
placed with :func:`~ethogram_world2d.placement.free_poses` (one robot per square metre fits
with room to spare). Every member names the ``"swarm"`` physics profile
(:mod:`ethogram_world2d.physics`: the force drive and a spatial hash).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["swarm_layout", "to_toml", "main", "MEMBERS"]

#: the family members the catalogue ships: name -> parameters of :func:`swarm_layout`
MEMBERS: dict[str, dict[str, Any]] = {
    "swarm-10": dict(side=10.0, homes=1, blocks=20, obstacle_density=0.02, seed=0),
    "swarm-32": dict(side=32.0, homes=4, blocks=200, obstacle_density=0.02, seed=0),
    "swarm-100": dict(side=100.0, homes=9, blocks=2000, obstacle_density=0.02, seed=0),
}

#: block side, metres (the size of the pens' blocks)
BLOCK_SIDE = 0.15


def swarm_layout(side: float, homes: int = 1, blocks: int = 20, obstacle_density: float = 0.02,
                 seed: int = 0, name: str | None = None) -> dict[str, Any]:
    """One member of the family, as the TOML-shaped dict :meth:`Arena.from_dict` reads.

    Args:
        side: the square's side, metres.
        homes: home regions, a square number (1, 4, 9...).
        blocks: blocks to scatter.
        obstacle_density: fraction of the floor the obstacles cover (0 for none).
        seed: the generator's seed.
        name: the arena name (default ``swarm-<side>``).
    """
    k = math.isqrt(homes)
    if homes < 1 or k * k != homes:
        raise ValueError(f"homes: expected a square number (1, 4, 9...), got {homes!r}")
    if not 0 <= obstacle_density < 0.5:
        raise ValueError(f"obstacle_density: expected 0 <= density < 0.5, got "
                         f"{obstacle_density!r}")
    if not side >= 4:
        raise ValueError(f"side: expected at least 4 metres, got {side!r}")
    rng = np.random.default_rng(seed)
    name = name or f"swarm-{side:g}"
    cell = side / k
    home_r = round(min(1.5, cell / 6), 3)
    centres = [(round(cell * (i + 0.5), 3), round(cell * (j + 0.5), 3))
               for j in range(k) for i in range(k)]
    regions = [{"name": f"home_{h}", "kind": "home", "shape": "circle", "x": x, "y": y,
                "radius": home_r} for h, (x, y) in enumerate(centres)]
    landmarks = [{"name": f"home_{h}", "class": "home", "x": x, "y": y, "radius": 0.08}
                 for h, (x, y) in enumerate(centres)]
    obstacles: list[dict[str, Any]] = []
    discs: list[tuple[float, float, float]] = []  # bounding discs of the obstacles so far
    covered, goal, tries = 0.0, obstacle_density * side * side, 0
    while covered < goal and tries < 100_000:
        tries += 1
        size = float(rng.uniform(0.3, 1.2))
        x, y = (float(v) for v in rng.uniform(size + 0.5, side - size - 0.5, 2))
        reach = size / math.sqrt(2)
        if any(math.hypot(x - hx, y - hy) < home_r + reach + 1.0 for hx, hy in centres):
            continue
        if any(math.hypot(x - ox, y - oy) < r + reach + 1.0 for ox, oy, r in discs):
            continue
        discs.append((x, y, reach))
        o = len(obstacles)
        if rng.random() < 0.5:
            obstacles.append({"name": f"obstacle_{o}", "shape": "circle", "x": round(x, 3),
                              "y": round(y, 3), "radius": round(size / 2, 3)})
            covered += math.pi * (size / 2) ** 2
        else:
            h = float(rng.uniform(0.3, 1.0)) * size
            obstacles.append({"name": f"obstacle_{o}", "shape": "box", "x": round(x, 3),
                              "y": round(y, 3), "w": round(size, 3), "h": round(h, 3),
                              "theta": round(float(rng.uniform(0, math.pi)), 3)})
            covered += size * h
    layout: dict[str, Any] = {
        "arena": {"name": name,
                  "description": f"swarm family: {side:g} m square, {homes} home(s), {blocks} "
                                 f"blocks, {obstacle_density:g} of the floor under obstacles",
                  "source": f"ethogram_world2d.swarm.swarm_layout(side={side:g}, homes={homes}, "
                            f"blocks={blocks}, obstacle_density={obstacle_density:g}, "
                            f"seed={seed})",
                  "width": float(side), "height": float(side), "physics": "swarm"},
        "obstacles": obstacles, "regions": regions, "landmarks": landmarks,
    }
    if blocks:
        from ethogram_world2d.arena import Arena
        from ethogram_world2d.placement import free_poses

        ground = Arena.from_dict(layout)
        poses = free_poses(ground, [BLOCK_SIDE / math.sqrt(2)] * blocks, rng=rng,
                           clearance=0.3, avoid_regions=("home",))
        layout["blocks"] = [{"name": f"block_{b}", "shape": "box", "x": round(p.x, 3),
                             "y": round(p.y, 3), "w": BLOCK_SIDE, "h": BLOCK_SIDE,
                             "mass": 0.3, "friction": 0.4} for b, p in enumerate(poses)]
    return layout


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, float):
        return repr(v)
    return str(v)


def to_toml(layout: Mapping[str, Any], header: Sequence[str] = ()) -> str:
    """The layout as TOML: ``[arena]`` then one ``[[table]]`` per entry of each array."""
    lines = [f"# {h}" for h in header]
    lines += ["", "[arena]"] + [f"{k} = {_value(v)}" for k, v in layout["arena"].items()]
    for family in ("obstacles", "regions", "landmarks", "blocks"):
        for entry in layout.get(family, ()):
            lines += ["", f"[[{family}]]"] + [f"{k} = {_value(v)}" for k, v in entry.items()]
    return "\n".join(lines) + "\n"


def member_toml(name: str) -> str:
    """The text of catalogue member ``name`` (:data:`MEMBERS`)."""
    params = MEMBERS[name]
    return to_toml(swarm_layout(name=name, **params),
                   header=(f"{name}: a member of the swarm arena family, generated by "
                           f"python -m ethogram_world2d.swarm --name {name}",))


def main(argv: Sequence[str] | None = None) -> int:
    """Print a member of the family as TOML (a shipped one by ``--name``)."""
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="python -m ethogram_world2d.swarm",
        description=__doc__.split("\n\n")[0])
    parser.add_argument("--name", help=f"a shipped member ({', '.join(MEMBERS)}) or the name "
                                       "of a new one")
    parser.add_argument("--side", type=float, help="side of the square, metres")
    parser.add_argument("--homes", type=int, default=1, help="home regions, a square number")
    parser.add_argument("--blocks", type=int, default=20, help="blocks")
    parser.add_argument("--obstacle-density", type=float, default=0.02,
                        help="fraction of the floor under obstacles (default 0.02)")
    parser.add_argument("--seed", type=int, default=0, help="generator seed (default 0)")
    args = parser.parse_args(argv)
    if args.side is None:
        if args.name not in MEMBERS:
            parser.error(f"give --side, or --name of a shipped member ({', '.join(MEMBERS)})")
        print(member_toml(args.name), end="")
        return 0
    try:
        layout = swarm_layout(args.side, args.homes, args.blocks, args.obstacle_density,
                              args.seed, args.name)
    except ValueError as exc:
        parser.exit(2, f"error: {exc}\n")
    print(to_toml(layout), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
