"""Drawing a world: RGB frames without any display, a pygame window for ``human`` mode.

pygame draws on an off-screen ``pygame.Surface`` (no display, no SDL video driver needed) and
``pygame.surfarray`` turns it into a numpy frame; only :func:`show` opens a window. Chosen over
a numpy-only rasteriser for anti-aliased shapes and text labels (the behavior in control) at
no cost in code; pygame is therefore a dependency, but nothing here touches a display unless
``human`` rendering is asked for.

The static layout (floor, regions, walls, obstacles, landmarks) is drawn once per renderer;
a frame blits it and draws blocks, robots (with a heading tick, red outline while touching
something), optional sensor rays and labels on top.

A robot's colour is its body's ``color`` (a body or robot-spec parameter). Robots are told
apart by group (the agent prefix, ``pioneer`` of ``pioneer_0``): when a group's colour is
already another group's — two groups of the same body, say — it takes the next colour of
:data:`PALETTE` instead. A label names the robot and what it is doing (``pioneer_0: search``)
in a light box outlined in the robot's colour, so it reads on any floor, and the box is kept
inside the frame (a robot at the right or top wall keeps its whole label);
:attr:`Renderer.label_boxes` says where each label went.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
import pygame  # noqa: E402

if TYPE_CHECKING:  # annotations only: the world imports this module, not the reverse
    from ethogram_world2d.world import World

__all__ = ["Renderer", "show", "close", "save_png", "group_colours", "PALETTE"]


def group_of(agent: str) -> str:
    """The group (agent prefix) of ``agent``: ``r1`` of ``r1_2``."""
    head, sep, tail = agent.rpartition("_")
    return head if sep and tail.isdigit() else agent


def group_colours(robots: Mapping[str, tuple[int, int, int]]) -> dict[str, tuple[int, ...]]:
    """Each robot's drawing colour: its own, unless an earlier group already has that colour
    (then the group's next free :data:`PALETTE` colour, for every robot of the group)."""
    taken: dict[tuple[int, ...], str] = {}
    by_group: dict[str, tuple[int, ...]] = {}
    out = {}
    for agent, colour in robots.items():
        group = group_of(agent)
        if group not in by_group:
            colour = tuple(int(c) for c in colour)
            if colour in taken:
                colour = next((c for c in PALETTE if c not in taken), colour)
            taken[colour] = group
            by_group[group] = colour
        out[agent] = by_group[group]
    return out

_MARGIN = 0.1  # metres of border around the arena (walls are drawn in it)
_WALL = (90, 70, 50)
_BORDER = (50, 50, 50)
_TEXT = (20, 20, 20)
_RAY = (255, 60, 60)
_TOUCH = (220, 30, 30)
_LABEL_BOX = (250, 250, 245)
#: colours for groups whose body colour another group already has (tab10, without grey)
PALETTE = ((31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
           (140, 86, 75), (227, 119, 194), (188, 189, 34), (23, 190, 207))


class Renderer:
    """Draws frames of one world (its arena and robots)."""

    def __init__(self, world: World) -> None:
        self.world = world
        arena = world.arena
        self.scale = world.render_width / (arena.width + 2 * _MARGIN)
        self.size = (world.render_width, int(round((arena.height + 2 * _MARGIN) * self.scale)))
        self.surface = pygame.Surface(self.size)
        self.background = self._background()
        if not pygame.font.get_init():
            pygame.font.init()
        self.font = pygame.font.Font(None, max(12, int(self.size[0] / 32)))
        self.small = pygame.font.Font(None, max(10, int(self.size[0] / 45)))
        #: where each robot's label was drawn in the last frame (pixels, inside the frame)
        self.label_boxes: dict[str, pygame.Rect] = {}
        self._colours: dict[str, tuple[int, ...]] | None = None

    def colours(self) -> dict[str, tuple[int, ...]]:
        """Each robot's colour, groups told apart (see :func:`group_colours`)."""
        robots = self.world._robot_list()
        if self._colours is None or len(self._colours) != len(robots):
            self._colours = group_colours(
                {name: r.params.color for name, r in zip(self.world.robots, robots)})
        return self._colours

    def px(self, x: float, y: float) -> tuple[float, float]:
        """Pixel coordinates of an arena point."""
        return ((x + _MARGIN) * self.scale, self.size[1] - (y + _MARGIN) * self.scale)

    def _shape(self, surf: pygame.Surface, shape: Any, color, width: int = 0,
               pose: tuple[float, float, float] | None = None) -> None:
        x, y, th = pose if pose is not None else (shape.x, shape.y, shape.theta)
        if shape.kind == "circle":
            pygame.draw.circle(surf, color, self.px(x, y), max(1.0, shape.radius * self.scale),
                               width)
            return
        c, s = math.cos(th), math.sin(th)
        pts = [self.px(x + c * a - s * b, y + s * a + c * b) for a, b in shape.local_vertices()]
        pygame.draw.polygon(surf, color, pts, width)

    def _background(self) -> pygame.Surface:
        arena = self.world.arena
        surf = pygame.Surface(self.size)
        surf.fill(_BORDER)
        if arena.walls:  # the walls stand outside the arena's 0..width x 0..height
            t = arena.wall_thickness
            x0, y0 = self.px(-t, arena.height + t)
            surf.fill(_WALL, pygame.Rect(x0, y0, (arena.width + 2 * t) * self.scale,
                                         (arena.height + 2 * t) * self.scale))
        x0, y0 = self.px(0.0, arena.height)
        floor = pygame.Rect(x0, y0, arena.width * self.scale, arena.height * self.scale)
        surf.fill(arena.floor_color, floor)
        surf.set_clip(floor)
        for r in sorted(arena.regions, key=lambda r: r.kind != "dark"):  # dark tiles below
            self._shape(surf, r.shape, r.color)
        surf.set_clip(None)
        for ob in arena.obstacles:
            self._shape(surf, ob.shape, ob.color)
        for lm in arena.landmarks:
            pygame.draw.circle(surf, lm.color, self.px(lm.x, lm.y), lm.radius * self.scale)
            pygame.draw.circle(surf, _TEXT, self.px(lm.x, lm.y), lm.radius * self.scale, 1)
        return surf

    def frame(self, snapshot: Mapping[str, Any], labels: Mapping[str, str] | None = None,
              rays: bool = False, starts: bool = False) -> np.ndarray:
        """The RGB frame (``H x W x 3`` uint8) of ``snapshot``; ``starts`` marks the arena's
        named start poses."""
        world = self.world
        surf = self.surface
        surf.blit(self.background, (0, 0))
        if starts:
            for st in world.arena.starts:
                centre = self.px(st.x, st.y)
                pygame.draw.circle(surf, (90, 90, 200), centre, st.radius * self.scale, 1)
                pygame.draw.line(surf, (90, 90, 200), centre, self.px(
                    st.x + st.radius * math.cos(st.theta), st.y + st.radius * math.sin(st.theta)),
                    2)
                img = self.small.render(st.name, True, (60, 60, 160))
                surf.blit(img, (centre[0] - img.get_width() / 2, centre[1] + 2))
        for blk, pose in zip(world.arena.blocks, snapshot.get("blocks", ()), strict=False):
            self._shape(surf, blk.shape, blk.color, pose=tuple(pose))
            self._shape(surf, blk.shape, _TEXT, width=1, pose=tuple(pose))
        if rays and snapshot.get("step") == world.steps:
            self._rays(surf)
        touching = snapshot.get("touching", {})
        colours = self.colours()
        self.label_boxes = {}
        for i, name in enumerate(world.robots):
            pose = snapshot["robots"].get(name)
            if pose is None:
                continue
            x, y, th = pose
            p = world._robot_list()[i].params
            outline = _TOUCH if touching.get(name) else _TEXT
            c, s = math.cos(th), math.sin(th)
            for part in p.low_parts:
                pts = [self.px(x + c * a - s * b, y + s * a + c * b) for a, b in part]
                pygame.draw.polygon(surf, outline, pts)
            if p.footprint:
                pts = [self.px(x + c * a - s * b, y + s * a + c * b) for a, b in p.footprint]
                pygame.draw.polygon(surf, colours[name], pts)
                pygame.draw.polygon(surf, outline, pts, 2)
            else:
                pygame.draw.circle(surf, colours[name], self.px(x, y),
                                   max(2.0, p.radius * self.scale))
                pygame.draw.circle(surf, outline, self.px(x, y),
                                   max(2.0, p.radius * self.scale), 2)
            tip = self.px(x + p.radius * math.cos(th), y + p.radius * math.sin(th))
            pygame.draw.line(surf, (255, 255, 255), self.px(x, y), tip, 2)
            text = (labels or {}).get(name)
            if text:
                self._label(surf, name, f"{name}: {text}", self.px(x + p.radius, y + p.radius),
                            colours[name])
        stamp = self.font.render(f"t = {snapshot.get('time', 0.0):.1f} s", True, (230, 230, 230))
        surf.blit(stamp, (4, 2))
        # one copy in pygame's row order (surfarray's is column-major, and transposing it back
        # cost as much as drawing)
        return np.frombuffer(bytearray(pygame.image.tobytes(surf, "RGB")), np.uint8).reshape(
            surf.get_height(), surf.get_width(), 3)

    def _label(self, surf: pygame.Surface, name: str, text: str, at: tuple[float, float],
               colour: tuple[int, ...]) -> None:
        """``text`` in a light box outlined in ``colour``, up and right of ``at``, inside the
        frame (shifted left / down at the right / top edge)."""
        img = self.font.render(text, True, _TEXT)
        pad = 3
        box = pygame.Rect(0, 0, img.get_width() + 2 * pad, img.get_height() + 2 * pad)
        box.bottomleft = (int(at[0]) + 2, int(at[1]))
        box.clamp_ip(surf.get_rect())
        pygame.draw.rect(surf, _LABEL_BOX, box)
        pygame.draw.rect(surf, colour, box, 2)
        surf.blit(img, (box.x + pad, box.y + pad))
        self.label_boxes[name] = box

    def _rays(self, surf: pygame.Surface) -> None:
        from ethogram_world2d.raycast import batched_sweep

        world = self.world
        plan = world._plan_data
        dist = batched_sweep(world)
        pose = world.pose_array
        for k in range(len(plan.ray_robot)):
            r = int(plan.ray_robot[k])
            x, y, th = pose[r]
            lx, ly, la = plan.ray_local[k, :3]
            c, s = math.cos(th), math.sin(th)
            ox, oy = x + c * lx - s * ly, y + s * lx + c * ly
            a = th + la
            d = dist[k]
            pygame.draw.line(surf, _RAY, self.px(ox, oy),
                             self.px(ox + d * math.cos(a), oy + d * math.sin(a)), 1)


def show(frame: np.ndarray, window: Any = None) -> Any:
    """Show ``frame`` in a pygame window (opened on first use); returns the window."""
    if window is None:
        pygame.display.init()
        window = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
        pygame.display.set_caption("ethogram world2d")
    pygame.event.pump()
    pygame.surfarray.blit_array(window, frame.transpose(1, 0, 2))
    pygame.display.flip()
    return window


def close(window: Any) -> None:
    """Close the window :func:`show` opened."""
    pygame.display.quit()


def save_png(frame: np.ndarray, path: str | os.PathLike[str]) -> None:
    """Write an RGB frame to a PNG file."""
    surf = pygame.surfarray.make_surface(np.ascontiguousarray(frame.transpose(1, 0, 2)))
    pygame.image.save(surf, os.fspath(path))
