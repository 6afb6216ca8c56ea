"""The world scenes use: a simulation whose robots' sensors are planned, and a renderer.

One :class:`World` simulates one arena (:class:`~ethogram_world2d.simulation.Simulation`:
bodies, shapes, time, contacts) and adds the two things that read it: the sensor plan, laid
out once per reset (:class:`~ethogram_world2d.raycast.SensorPlan`), so that :meth:`observe`
is one compiled call, and the pygame renderer (:mod:`ethogram_world2d.render`). It knows
nothing of controllers. The loop is::

    world = World(Arena.named("pen-multi"), control_period=0.1, substeps=2)
    world.add_robot("pioneer_0", PioneerBody(), "pioneer_0")     # a start pose name or a Pose
    observations = world.reset(seed=0)                            # {robot: {sensor key: reading}}
    world.step({"pioneer_0": Command(0.2, 0.2)})                  # wheel speeds, m/s
    observations = world.observe()
    world.events("pioneer_0")                                     # ("bump", ...)

**Sensing.** ``observe`` casts every ray of every robot, and computes every camera, floor sensor
and contact sensor, in one compiled call (:mod:`ethogram_world2d._kernels`); the plain
``Sensor.read`` path, one pymunk query per ray, is the reference the tests hold it to
(``observe(reference=True)``).

**Why a layer of its own.** The world used to be one class that built the sensor plan and the
renderer, whose modules imported the world back: an import circle, and a 1,200-line module.
Now the floor plan runs one way -- geometry and pymunk adapters, the simulation, the sensors
and their plan, the renderer, this module on top -- and ``tests/test_world2d_layers.py``
fails if an import runs back down-to-up.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ethogram import Pose
from ethogram_world2d import _notice
from ethogram_world2d.arena import Arena
from ethogram_world2d.physics import Physics
from ethogram_world2d.raycast import SensorPlan
from ethogram_world2d.simulation import (
    BLOCK,
    GRAVITY,
    ROBOT,
    STATIC,
    RobotHandle,
    Simulation,
)

__all__ = ["World", "RobotHandle", "GRAVITY", "ROBOT", "BLOCK", "STATIC"]


class World(Simulation):
    """A simulation built from an :class:`Arena`, with its robots' sensors and a renderer.

    Args:
        arena: the layout.
        control_period: seconds per :meth:`step`.
        substeps: physics steps per control period.
        render_width: width in pixels of rendered frames (height follows the arena's aspect).
        physics: the physics profile, ``"reference"`` or ``"swarm"`` (or a
            :class:`~ethogram_world2d.physics.Physics`); default: the arena's ``physics`` key
            (see :mod:`ethogram_world2d.physics`).
    """

    def __init__(self, arena: Arena, *, control_period: float = 0.1, substeps: int = 2,
                 render_width: int = 480, physics: str | Physics | None = None) -> None:
        super().__init__(arena, control_period=control_period, substeps=substeps,
                         physics=physics)
        self._view_init(render_width)

    def _view_init(self, render_width: int) -> None:
        self.render_width = render_width
        self._renderer: Any = None
        self._window: Any = None
        self._labels: dict[str, str] = {}

    # --- copies -------------------------------------------------------------------------------

    def __getstate__(self) -> dict[str, Any]:
        """The simulation's copy (:meth:`Simulation.__getstate__`), the frame width and the
        labels."""
        state = super().__getstate__()
        state.update(render_width=self.render_width, labels=dict(self._labels))
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        super().__setstate__(state)
        self._view_init(state["render_width"])
        self._labels = state["labels"]

    # --- episodes -----------------------------------------------------------------------------

    def reset(self, seed: int | None = None, poses: Mapping[str, Pose] | None = None
              ) -> dict[str, dict[str, Any]]:
        """Rebuild the world from the arena; every randomness below comes from ``seed``.

        Args:
            seed: the episode seed (``None``: 0).
            poses: start poses for this episode (a ``Pose``, ``(x, y, theta)`` or a start
                name per robot), instead of the ones given to :meth:`add_robot`.

        Returns:
            The first observations, as :meth:`observe`.
        """
        _notice.first_use_started()  # says so on stderr if the kernels compile for long
        self._reset(seed, poses)
        self._plan_data = SensorPlan.build(self)  # the batched sensor arrays, once per reset
        observations = self.observe()
        _notice.first_use_paused()  # what the caller does before the first step is not ours
        return observations

    # --- sensing ------------------------------------------------------------------------------

    def observe(self, reference: bool = False) -> dict[str, dict[str, Any]]:
        """Every robot's readings, by robot name then sensor key.

        Args:
            reference: read every sensor through its plain ``read`` (one pymunk query per ray)
                instead of the batched kernels — slow; the fast path is tested against it.
        """
        if self._space is None:
            raise RuntimeError("call reset() before observe()")
        if reference:
            return {r.name: {k: s.read(r.handle) for k, s in r.body.sensors().items()}
                    for r in self._robots}
        return self._plan_data.observe(self)

    def observe_arrays(self) -> dict[str, np.ndarray]:
        """Every robot's readings as arrays, for swarms and batched learners: per sensor key,
        one ``float32`` array of shape ``(robots, width)`` in :attr:`robots` order (a camera's
        ``(classes, 4)`` reading flattened into its row, a contact sensor's 0 / 1 a column).

        The values are :meth:`observe`'s, without building a dict per robot; a robot that
        has no sensor under a key has a row of NaN there. Commands go back as one array too:
        ``step(commands)`` with ``commands`` of shape ``(robots, 2)``.
        """
        if self._space is None:
            raise RuntimeError("call reset() before observe_arrays()")
        return self._plan_data.arrays(self)

    # --- rendering ----------------------------------------------------------------------------

    def drawing(self) -> dict[str, Any]:
        """The world as vector shapes for ``ethogram view`` (:mod:`ethogram_world2d.drawing`)."""
        from ethogram_world2d.drawing import drawing

        return drawing(self)

    def set_labels(self, labels: Mapping[str, str]) -> None:
        """Text drawn beside each robot in later frames (e.g. the behavior in control)."""
        self._labels = dict(labels)

    def render_snapshot(self, snapshot: Mapping[str, Any],
                        labels: Mapping[str, str] | None = None, rays: bool = False,
                        starts: bool = False) -> np.ndarray:
        """An RGB frame (``H x W x 3`` uint8) of ``snapshot``, without touching the simulation.

        Args:
            snapshot: what :meth:`snapshot` returned (now or recorded earlier).
            labels: text per robot (default: the last :meth:`set_labels`).
            rays: draw the range sensors' rays (only when ``snapshot`` is of the current step).
            starts: mark the arena's named start poses.
        """
        return self._get_renderer().frame(snapshot, labels if labels is not None
                                          else self._labels, rays=rays, starts=starts)

    def render(self, mode: str = "rgb_array", labels: Mapping[str, str] | None = None,
               rays: bool = False) -> np.ndarray | None:
        """Draw the current state: ``"rgb_array"`` returns the frame, ``"human"`` shows it in a
        pygame window (and returns ``None``)."""
        if mode not in ("rgb_array", "human"):
            raise ValueError(f"render mode {mode!r}: use 'rgb_array' or 'human'")
        if self._space is None:
            raise RuntimeError("call reset() before render()")
        frame = self.render_snapshot(self.snapshot(), labels, rays=rays)
        if mode == "rgb_array":
            return frame
        from ethogram_world2d import render  # pygame: imported when something is drawn

        self._window = render.show(frame, self._window)
        return None

    def close(self) -> None:
        """Close the human window, if any, and empty the physics space."""
        super().close()
        if self._window is not None:
            from ethogram_world2d import render

            render.close(self._window)
            self._window = None

    def _get_renderer(self) -> Any:
        if self._renderer is None:
            from ethogram_world2d.render import Renderer

            self._renderer = Renderer(self)
        return self._renderer
