"""Arena layouts: walls, static obstacles, movable blocks, floor regions, landmarks, start poses.

An arena is a *value*: parsed and validated once from a TOML file (``Arena.from_toml``) or
looked up by its registered name (``Arena.named``), then handed to as many
:class:`~ethogram_world2d.World` instances as wanted. Validation happens here, at the boundary,
so that a typo in a layout is reported with the file, the dotted key and the fix
(:class:`ethogram.errors.SpecError`) instead of surfacing as a strange collision later.

Units are metres and radians everywhere; the origin is the lower-left corner of the arena,
``x`` to the right, ``y`` up, headings counter-clockwise from ``+x``. The schema is documented
in ``docs/arenas.md``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs

from ethogram.errors import SpecError, suggest
from ethogram.spec import load_toml
from ethogram_world2d.physics import PROFILES

__all__ = [
    "Arena",
    "Shape",
    "Obstacle",
    "Block",
    "Region",
    "Landmark",
    "Start",
    "REGION_KINDS",
]

#: Floor region kinds. ``dark`` regions are forbidden to robots that avoid dark floor (P2's
#: R1 robots, Michaud & Mataric 1998, sec. 4.2); ``home`` and ``goal`` are task targets.
REGION_KINDS = ("floor", "home", "goal", "dark")

SHAPES = ("box", "circle", "polygon")

_TOP_KEYS = ("arena", "obstacles", "blocks", "regions", "landmarks", "starts")
_ARENA_KEYS = ("name", "description", "source", "width", "height", "walls", "wall_thickness",
               "floor_color", "start_clearance", "physics")
_SHAPE_KEYS = ("shape", "x", "y", "theta", "w", "h", "radius", "points")
_OBSTACLE_KEYS = ("name", "color", *_SHAPE_KEYS)
_BLOCK_KEYS = ("name", "color", "mass", "friction", "class", *_SHAPE_KEYS)
_REGION_KEYS = ("name", "kind", "darkness", "color", *_SHAPE_KEYS)
_LANDMARK_KEYS = ("name", "class", "x", "y", "radius", "color")
_START_KEYS = ("name", "x", "y", "theta", "radius")

#: Default colours (RGB) by object family, used when a layout names none.
DEFAULT_COLORS = {
    "obstacle": (120, 120, 120),
    "block": (255, 105, 180),  # P2's blocks are pink (Michaud & Mataric 1998, sec. 3)
    "home": (60, 180, 75),  # P2's home is a green cylinder (sec. 3)
    "goal": (250, 200, 40),
    "dark": (40, 40, 40),
    "floor": (200, 200, 200),
    "landmark": (60, 180, 75),
}
#: metres: side of a block (diameter of a round one) when the layout gives none
DEFAULT_BLOCK_SIZE = 0.15
#: darkness of a floor region when the layout gives none, by kind
DEFAULT_DARKNESS = {"floor": 0.0, "home": 0.0, "goal": 0.0, "dark": 1.0}


def _color(value: Any, file: object, key: str) -> tuple[int, int, int]:
    text = value if isinstance(value, str) else ""
    if len(text) == 7 and text[0] == "#":
        try:
            return (int(text[1:3], 16), int(text[3:5], 16), int(text[5:7], 16))
        except ValueError:
            pass
    if (isinstance(value, list) and len(value) == 3
            and all(isinstance(c, int) and 0 <= c <= 255 for c in value)):
        return (value[0], value[1], value[2])
    raise SpecError(file, key, f"cannot read a colour from {value!r}",
                    'write color = "#rrggbb" or color = [r, g, b] with 0..255 values')


@attrs.frozen
class Shape:
    """A planar shape placed in the arena: a box, a circle or a convex polygon.

    ``points`` are in the shape's own frame (relative to ``(x, y)``, rotated by ``theta``).
    """

    kind: str
    x: float
    y: float
    theta: float = 0.0
    w: float = 0.0
    h: float = 0.0
    radius: float = 0.0
    points: tuple[tuple[float, float], ...] = ()
    #: ``(cos theta, sin theta)``, computed once (``contains`` runs every step)
    _trig: tuple[float, float] = attrs.field(init=False, eq=False, repr=False)

    @_trig.default
    def _compute_trig(self) -> tuple[float, float]:
        return math.cos(self.theta), math.sin(self.theta)

    def local_vertices(self) -> tuple[tuple[float, float], ...]:
        """Polygon vertices in the shape's frame, counter-clockwise (empty for circles)."""
        if self.kind == "box":
            hw, hh = self.w / 2, self.h / 2
            return ((-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh))
        return self.points

    def vertices(self) -> tuple[tuple[float, float], ...]:
        """Polygon vertices in arena coordinates (empty for circles)."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return tuple((self.x + c * px - s * py, self.y + s * px + c * py)
                     for px, py in self.local_vertices())

    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)``."""
        if self.kind == "circle":
            r = self.radius
            return (self.x - r, self.y - r, self.x + r, self.y + r)
        xs = [v[0] for v in self.vertices()]
        ys = [v[1] for v in self.vertices()]
        return (min(xs), min(ys), max(xs), max(ys))

    def contains(self, x: float, y: float) -> bool:
        """Whether the point ``(x, y)`` lies inside (or on) the shape."""
        dx, dy = x - self.x, y - self.y
        if self.kind == "circle":
            return dx * dx + dy * dy <= self.radius * self.radius
        c, s = self._trig
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        if self.kind == "box":
            return abs(lx) <= self.w / 2 and abs(ly) <= self.h / 2
        pts = self.points
        inside = False
        j = len(pts) - 1
        for i in range(len(pts)):
            xi, yi = pts[i]
            xj, yj = pts[j]
            if (yi > ly) != (yj > ly) and lx < (xj - xi) * (ly - yi) / (yj - yi) + xi:
                inside = not inside
            j = i
        return inside

    @property
    def area(self) -> float:
        if self.kind == "circle":
            return math.pi * self.radius**2
        pts = self.local_vertices()
        return abs(sum(pts[i - 1][0] * pts[i][1] - pts[i][0] * pts[i - 1][1]
                       for i in range(len(pts)))) / 2


@attrs.frozen
class Obstacle:
    """A static obstacle (walls inside the pen, boxes, pillars)."""

    name: str
    shape: Shape
    color: tuple[int, int, int] = DEFAULT_COLORS["obstacle"]


@attrs.frozen
class Block:
    """A movable object robots push (P2's pink blocks)."""

    name: str
    shape: Shape
    #: kilograms
    mass: float = 0.2
    #: Coulomb coefficient of the block on the floor (ground friction = friction * m * g)
    friction: float = 0.5
    #: the class a colour camera reports it as
    cls: str = "block"
    color: tuple[int, int, int] = DEFAULT_COLORS["block"]


@attrs.frozen
class Region:
    """A floor region: home, goal, dark (forbidden) tiles, or plain marked floor."""

    name: str
    kind: str
    shape: Shape
    #: what a floor-darkness sensor reads over it, 0 (bright) .. 1 (black)
    darkness: float = 0.0
    color: tuple[int, int, int] = DEFAULT_COLORS["floor"]


@attrs.frozen
class Landmark:
    """A visual marker a colour camera sees but nothing collides with (P2's green home cylinder)."""

    name: str
    cls: str
    x: float
    y: float
    radius: float = 0.08
    color: tuple[int, int, int] = DEFAULT_COLORS["landmark"]


@attrs.frozen
class Start:
    """A named start pose; ``radius`` is the clearance no other start may intrude on."""

    name: str
    x: float
    y: float
    theta: float = 0.0
    radius: float = 0.15


@attrs.frozen
class Arena:
    """A validated arena layout.

    Build it with :meth:`from_toml`, :meth:`from_dict` or :meth:`named`.
    """

    name: str
    width: float
    height: float
    walls: bool = True
    wall_thickness: float = 0.05
    obstacles: tuple[Obstacle, ...] = ()
    blocks: tuple[Block, ...] = ()
    regions: tuple[Region, ...] = ()
    landmarks: tuple[Landmark, ...] = ()
    starts: tuple[Start, ...] = ()
    floor_color: tuple[int, int, int] = (235, 235, 225)
    description: str = ""
    source: str = ""
    file: str | None = None
    #: the physics profile worlds of this arena use unless told otherwise
    #: (:mod:`ethogram_world2d.physics`)
    physics: str = "reference"

    # --- constructors -------------------------------------------------------------------------

    @classmethod
    def from_toml(cls, path: str | Path) -> Arena:
        """Read and validate an arena TOML file."""
        return cls.from_dict(load_toml(path), file=path)

    @classmethod
    def named(cls, name: str, pm: Any = None) -> Arena:
        """The arena registered as ``name`` (``ethogram_register_arenas``).

        Args:
            name: a registered arena name, e.g. ``"pen-multi"``; a path to a TOML file also works.
            pm: the plugin manager to look in (default: a fresh one, as the CLI sees them).
        """
        from ethogram.errors import UnknownComponentError

        path = Path(name)
        if name.endswith(".toml"):
            if not path.is_file():
                raise SpecError(None, "arena", f"arena file {name!r} not found (a name ending "
                                f"in .toml is read as a file)", "check the path; in an "
                                "experiment spec it is relative to the spec's directory")
            return cls.from_toml(path)
        if pm is None:
            from ethogram.plugins import get_plugin_manager

            pm = get_plugin_manager()
        try:
            return cls.from_toml(pm.arenas.get(name))
        except UnknownComponentError as exc:
            raise UnknownComponentError(
                "arena", name, exc.installed,
                hint="it was not tried as a file: an arena file's path ends in .toml") from None

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], file: object = None) -> Arena:
        """Validate a parsed layout; every problem is a :class:`SpecError` at its key."""
        _keys(data, _TOP_KEYS, file, "")
        head = data.get("arena")
        if not isinstance(head, Mapping):
            raise SpecError(file, "arena", "missing [arena] table",
                            "add [arena] with name, width and height (metres)")
        _keys(head, _ARENA_KEYS, file, "arena.")
        width = _positive(head, "width", file, "arena.", required=True)
        height = _positive(head, "height", file, "arena.", required=True)
        walls = head.get("walls", True)
        if not isinstance(walls, bool):
            raise SpecError(file, "arena.walls", f"expected true or false, got {walls!r}",
                            "write walls = true to enclose the arena")
        thickness = _positive(head, "wall_thickness", file, "arena.", default=0.05)
        clearance = _positive(head, "start_clearance", file, "arena.", default=0.15)
        name = head.get("name", Path(str(file)).stem if file else "arena")
        if not isinstance(name, str) or not name:
            raise SpecError(file, "arena.name", f"expected a non-empty string, got {name!r}",
                            'write name = "my-arena"')
        physics = head.get("physics", "reference")
        if physics not in PROFILES:
            close = suggest(str(physics), PROFILES)
            raise SpecError(file, "arena.physics", f"unknown physics profile {physics!r}",
                            (f"did you mean {close!r}? " if close else "")
                            + f"use one of: {', '.join(PROFILES)}")
        ctx = _Context(file, width, height)
        obstacles = tuple(
            Obstacle(_name(t, "obstacles", i, file), ctx.shape(t, f"obstacles[{i}]"),
                     _color(t["color"], file, f"obstacles[{i}].color") if "color" in t
                     else DEFAULT_COLORS["obstacle"])
            for i, t in enumerate(_array(data, "obstacles", _OBSTACLE_KEYS, file)))
        blocks = []
        for i, t in enumerate(_array(data, "blocks", _BLOCK_KEYS, file)):
            key = f"blocks[{i}]"
            shape = ctx.shape(t, key, default="box", size=DEFAULT_BLOCK_SIZE)
            blocks.append(Block(
                _name(t, "blocks", i, file), shape,
                mass=_positive(t, "mass", file, key + ".", default=0.2),
                friction=_non_negative(t, "friction", file, key + ".", default=0.5),
                cls=_string(t, "class", file, key + ".", default="block"),
                color=_color(t["color"], file, key + ".color") if "color" in t
                else DEFAULT_COLORS["block"]))
        regions = []
        for i, t in enumerate(_array(data, "regions", _REGION_KEYS, file)):
            key = f"regions[{i}]"
            kind = t.get("kind", "floor")
            if kind not in REGION_KINDS:
                close = suggest(str(kind), REGION_KINDS)
                raise SpecError(file, f"{key}.kind", f"unknown region kind {kind!r}",
                                (f"did you mean {close!r}? " if close else "")
                                + f"use one of: {', '.join(REGION_KINDS)}")
            darkness = t.get("darkness", DEFAULT_DARKNESS[kind])
            if (isinstance(darkness, bool) or not isinstance(darkness, int | float)
                    or not 0 <= darkness <= 1):
                raise SpecError(file, f"{key}.darkness",
                                f"expected a number in 0..1, got {darkness!r}",
                                "write darkness = 1.0 for black tiles, 0.0 for bright floor")
            regions.append(Region(
                _name(t, "regions", i, file), kind, ctx.shape(t, key, default="box"),
                float(darkness),
                _color(t["color"], file, key + ".color") if "color" in t
                else DEFAULT_COLORS[kind]))
        landmarks = []
        for i, t in enumerate(_array(data, "landmarks", _LANDMARK_KEYS, file)):
            key = f"landmarks[{i}]"
            x, y = _number(t, "x", file, key + ".", required=True), _number(
                t, "y", file, key + ".", required=True)
            radius = _positive(t, "radius", file, key + ".", default=0.08)
            ctx.inside(Shape("circle", x, y, radius=radius), key)
            landmarks.append(Landmark(
                _name(t, "landmarks", i, file), _string(t, "class", file, key + ".",
                                                        default="home"),
                x, y, radius,
                _color(t["color"], file, key + ".color") if "color" in t
                else DEFAULT_COLORS["landmark"]))
        starts = []
        for i, t in enumerate(_array(data, "starts", _START_KEYS, file)):
            key = f"starts[{i}]"
            x, y = _number(t, "x", file, key + ".", required=True), _number(
                t, "y", file, key + ".", required=True)
            radius = _positive(t, "radius", file, key + ".", default=clearance)
            start = Start(_name(t, "starts", i, file), x, y,
                          _number(t, "theta", file, key + ".", default=0.0), radius)
            ctx.inside(Shape("circle", x, y, radius=radius), key)
            for j, other in enumerate(starts):
                gap = math.hypot(other.x - x, other.y - y)
                if gap < other.radius + radius:
                    raise SpecError(
                        file, f"{key}.x",
                        f"start {start.name!r} overlaps start {other.name!r} (starts[{j}]): "
                        f"centres {gap:.3f} m apart, clearances need "
                        f"{other.radius + radius:.3f} m",
                        "move one of them apart or lower its radius")
            starts.append(start)
        _unique([o.name for o in obstacles] + [b.name for b in blocks], "obstacles/blocks",
                file)
        _unique([r.name for r in regions], "regions", file)
        _unique([s.name for s in starts], "starts", file)
        return cls(
            name=name, width=width, height=height, walls=walls, wall_thickness=thickness,
            obstacles=obstacles, blocks=tuple(blocks), regions=tuple(regions),
            landmarks=tuple(landmarks), starts=tuple(starts),
            floor_color=_color(head["floor_color"], file, "arena.floor_color")
            if "floor_color" in head else (235, 235, 225),
            description=str(head.get("description", "")), source=str(head.get("source", "")),
            file=None if file is None else str(file), physics=physics,
        )

    # --- queries ------------------------------------------------------------------------------

    def start(self, name: str) -> Start:
        """The start pose called ``name``."""
        for s in self.starts:
            if s.name == name:
                return s
        close = suggest(name, [s.name for s in self.starts])
        raise KeyError(f"arena {self.name!r} has no start {name!r}"
                       + (f"; did you mean {close!r}?" if close else "")
                       + f" (starts: {', '.join(s.name for s in self.starts) or 'none'})")

    def region(self, name: str) -> Region:
        """The floor region called ``name``."""
        for r in self.regions:
            if r.name == name:
                return r
        raise KeyError(f"arena {self.name!r} has no region {name!r} "
                       f"(regions: {', '.join(r.name for r in self.regions) or 'none'})")

    def regions_of(self, kind: str) -> tuple[Region, ...]:
        """The floor regions of ``kind`` (``"home"``, ``"dark"``...)."""
        return tuple(r for r in self.regions if r.kind == kind)

    def free_poses(self, radii: Sequence[float], **options: Any) -> list[Any]:
        """Start poses for robots of these radii, clear of the walls, obstacles, blocks and
        one another (:func:`ethogram_world2d.placement.free_poses`, which takes the options:
        ``rng`` or ``seed``, ``clearance``, ``avoid``, ``avoid_regions``)."""
        from ethogram_world2d.placement import free_poses

        return free_poses(self, radii, **options)


# --- validation helpers -----------------------------------------------------------------------


@attrs.define
class _Context:
    file: object
    width: float
    height: float

    def shape(self, t: Mapping[str, Any], key: str, default: str = "box",
              size: float | None = None) -> Shape:
        """The shape of table ``t``; ``size`` is the default side / diameter, if any."""
        kind = t.get("shape", default)
        if kind not in SHAPES:
            close = suggest(str(kind), SHAPES)
            raise SpecError(self.file, f"{key}.shape", f"unknown shape {kind!r}",
                            (f"did you mean {close!r}? " if close else "")
                            + f"use one of: {', '.join(SHAPES)}")
        p = key + "."
        f = self.file
        x = _number(t, "x", f, p, required=True)
        y = _number(t, "y", f, p, required=True)
        theta = _number(t, "theta", f, p, default=0.0)
        if kind == "box":
            need = size is None
            shape = Shape("box", x, y, theta,
                          w=_positive(t, "w", f, p, required=need, default=size or 0.0),
                          h=_positive(t, "h", f, p, required=need, default=size or 0.0))
        elif kind == "circle":
            shape = Shape("circle", x, y, theta, radius=_positive(
                t, "radius", f, p, required=size is None, default=(size or 0.0) / 2))
        else:
            points = t.get("points")
            if (not isinstance(points, list) or len(points) < 3 or not all(
                    isinstance(q, list) and len(q) == 2
                    and all(isinstance(c, int | float) and not isinstance(c, bool) for c in q)
                    for q in points)):
                raise SpecError(f, f"{key}.points", f"expected a list of [x, y] pairs, "
                                f"got {points!r}",
                                "write points = [[0, 0], [0.2, 0], [0.1, 0.2]] (metres, "
                                "relative to x, y)")
            pts = [(float(a), float(b)) for a, b in points]
            signed = sum(pts[i - 1][0] * pts[i][1] - pts[i][0] * pts[i - 1][1]
                         for i in range(len(pts)))
            if signed < 0:
                pts.reverse()
            if not _convex(pts):
                raise SpecError(f, f"{key}.points", "the polygon is not convex",
                                "split it into convex polygons (one entry each)")
            shape = Shape("polygon", x, y, theta, points=tuple(pts))
        self.inside(shape, key)
        return shape

    def inside(self, shape: Shape, key: str) -> None:
        xmin, ymin, xmax, ymax = shape.bounds()
        eps = 1e-9
        for coord, value, lo, hi in (("x", xmin, 0.0, self.width), ("x", xmax, 0.0, self.width),
                                     ("y", ymin, 0.0, self.height),
                                     ("y", ymax, 0.0, self.height)):
            if value < lo - eps or value > hi + eps:
                raise SpecError(
                    self.file, f"{key}.{coord}",
                    f"the object reaches {coord} = {value:.3f} m, outside the walls "
                    f"(0 .. {hi:g} m)",
                    "move it inside the arena or make it smaller")


def _convex(pts: list[tuple[float, float]]) -> bool:
    n = len(pts)
    for i in range(n):
        ax, ay = pts[i]
        bx, by = pts[(i + 1) % n]
        cx, cy = pts[(i + 2) % n]
        if (bx - ax) * (cy - by) - (by - ay) * (cx - bx) < -1e-12:
            return False
    return True


def _keys(table: Mapping[str, Any], allowed: tuple[str, ...], file: object, prefix: str) -> None:
    for key in table:
        if key not in allowed:
            close = suggest(key, allowed)
            raise SpecError(file, f"{prefix}{key}", "unknown key",
                            (f"did you mean {close!r}? " if close else "")
                            + f"allowed here: {', '.join(allowed)}")


def _array(data: Mapping[str, Any], key: str, allowed: tuple[str, ...], file: object
           ) -> list[Mapping[str, Any]]:
    value = data.get(key, [])
    if not isinstance(value, list) or not all(isinstance(t, Mapping) for t in value):
        raise SpecError(file, key, f"expected an array of tables, got {value!r}",
                        f"write each entry as [[{key}]]")
    for i, t in enumerate(value):
        _keys(t, allowed, file, f"{key}[{i}].")
    return value


def _name(t: Mapping[str, Any], family: str, i: int, file: object) -> str:
    name = t.get("name", f"{family.rstrip('s')}_{i}")
    if not isinstance(name, str) or not name:
        raise SpecError(file, f"{family}[{i}].name", f"expected a non-empty string, got {name!r}",
                        'write name = "..."')
    return name


def _unique(names: list[str], family: str, file: object) -> None:
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise SpecError(file, family, f"name {name!r} is used twice",
                            "give every entry its own name")
        seen.add(name)


def _number(t: Mapping[str, Any], key: str, file: object, prefix: str, *,
            required: bool = False, default: float = 0.0) -> float:
    if key not in t:
        if required:
            raise SpecError(file, f"{prefix}{key}", "missing", f"add {key} = <number>")
        return default
    value = t[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise SpecError(file, f"{prefix}{key}", f"expected a number, got {value!r}",
                        f"write {key} = <number> (metres or radians)")
    return float(value)


def _positive(t: Mapping[str, Any], key: str, file: object, prefix: str, *,
              required: bool = False, default: float = 0.0) -> float:
    value = _number(t, key, file, prefix, required=required, default=default)
    if value <= 0:
        raise SpecError(file, f"{prefix}{key}", f"must be positive, got {value!r}",
                        f"write {key} = <a positive number> (SI units)")
    return value


def _non_negative(t: Mapping[str, Any], key: str, file: object, prefix: str, *,
                  default: float = 0.0) -> float:
    value = _number(t, key, file, prefix, default=default)
    if value < 0:
        raise SpecError(file, f"{prefix}{key}", f"must not be negative, got {value!r}",
                        f"write {key} = <a number >= 0>")
    return value


def _string(t: Mapping[str, Any], key: str, file: object, prefix: str, *, default: str) -> str:
    value = t.get(key, default)
    if not isinstance(value, str) or not value:
        raise SpecError(file, f"{prefix}{key}", f"expected a non-empty string, got {value!r}",
                        f'write {key} = "..."')
    return value
