"""A world as vector shapes, for ``ethogram view`` (the scene convention ``drawing()``).

``render.py`` rasterises a frame with pygame; the view page draws the arena itself, in the
browser, from plain data: the static layout once (floor, regions, walls, obstacles,
landmarks), each robot's and block's outline in its own frame, and each robot's range-sensor
rays (mount and range), which the page casts against the drawn shapes when rays are shown.
The same colours as ``render.py`` are used so that a GIF and the page look alike.

Nothing here imports pygame: a page can be written on a machine without a display or SDL.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # annotations only: the world imports this module, not the reverse
    from ethogram_world2d.arena import Shape
    from ethogram_world2d.world import World

__all__ = ["drawing", "hex_color"]

#: the border and wall colours of :mod:`ethogram_world2d.render`
_BORDER = (50, 50, 50)
_WALL = (90, 70, 50)
#: metres of border drawn around the walls (as the renderer's margin)
_MARGIN = 0.1


def hex_color(rgb: tuple[int, int, int]) -> str:
    """``(255, 0, 16) -> "#ff0010"``."""
    r, g, b = (max(0, min(255, int(v))) for v in rgb[:3])
    return f"#{r:02x}{g:02x}{b:02x}"


def _round(points: Any) -> list[list[float]]:
    return [[round(float(x), 4), round(float(y), 4)] for x, y in points]


def _shape(shape: Shape, fill: tuple[int, int, int], *, solid: bool, name: str = ""
           ) -> dict[str, Any]:
    out: dict[str, Any] = {"fill": hex_color(fill), "solid": solid}
    if name:
        out["name"] = name
    if shape.kind == "circle":
        out["circle"] = [round(shape.x, 4), round(shape.y, 4), round(shape.radius, 4)]
    else:
        out["polygon"] = _round(shape.vertices())
    return out


def _box(x0: float, y0: float, x1: float, y1: float, fill: tuple[int, int, int]) -> dict:
    return {"polygon": _round(((x0, y0), (x1, y0), (x1, y1), (x0, y1))),
            "fill": hex_color(fill), "solid": True}


def _rays(world: World) -> dict[str, list[list[float]]]:
    """Each robot's range rays: ``[x, y, angle, range]`` in the robot's frame."""
    plan = getattr(world, "_plan_data", None)
    out: dict[str, list[list[float]]] = {name: [] for name in world.robots}
    if plan is None:  # not reset yet: no sensor plan
        return out
    names = world.robots
    for k in range(len(plan.ray_robot)):
        x, y, angle = (round(float(v), 4) for v in plan.ray_local[k, :3])
        out[names[int(plan.ray_robot[k])]].append([x, y, angle, round(float(plan.ray_range[k]), 4)])
    return out


def drawing(world: World) -> dict[str, Any]:
    """The world as plain data: static shapes, robot and block outlines, ray mounts.

    Returns:
        ``{"bounds": [x0, y0, x1, y1], "background", "shapes": [...], "robots": {name:
        {"color", "radius", "footprint", "parts", "rays"}}, "blocks": [{"color", "polygon" |
        "radius"}]}``; a shape is ``{"polygon": [[x, y], ...]}`` or ``{"circle": [x, y, r]}``
        with ``fill`` and ``solid`` (rays stop at solid shapes). Coordinates in metres.
    """
    arena = world.arena
    t = arena.wall_thickness if arena.walls else 0.0
    w, h = arena.width, arena.height
    shapes: list[dict[str, Any]] = []
    if arena.walls:  # four boxes outside 0..w x 0..h: rays stop at their inner faces
        shapes += [_box(-t, -t, w + t, 0.0, _WALL), _box(-t, h, w + t, h + t, _WALL),
                   _box(-t, 0.0, 0.0, h, _WALL), _box(w, 0.0, w + t, h, _WALL)]
    floor = _box(0.0, 0.0, w, h, arena.floor_color)
    floor["solid"] = False
    shapes.append(floor)
    for region in sorted(arena.regions, key=lambda r: r.kind != "dark"):  # dark tiles below
        shapes.append(_shape(region.shape, region.color, solid=False, name=region.name))
    for obstacle in arena.obstacles:
        shapes.append(_shape(obstacle.shape, obstacle.color, solid=True, name=obstacle.name))
    for landmark in arena.landmarks:
        shapes.append({"circle": [landmark.x, landmark.y, landmark.radius],
                       "fill": hex_color(landmark.color), "solid": False, "name": landmark.name})
    rays = _rays(world)
    robots = {}
    for robot in world._robot_list():
        p = robot.params
        robots[robot.name] = {
            "color": hex_color(p.color),
            "radius": round(p.radius, 4),
            "footprint": _round(p.footprint) if p.footprint else None,
            "parts": [_round(part) for part in p.low_parts],
            "rays": rays.get(robot.name, []),
        }
    blocks = []
    for block in arena.blocks:
        entry: dict[str, Any] = {"color": hex_color(block.color)}
        if block.shape.kind == "circle":
            entry["radius"] = round(block.shape.radius, 4)
        else:
            entry["polygon"] = _round(block.shape.local_vertices())
        blocks.append(entry)
    m = t + _MARGIN
    return {"bounds": [-m, -m, w + m, h + m], "background": hex_color(_BORDER),
            "shapes": shapes, "robots": robots, "blocks": blocks}
