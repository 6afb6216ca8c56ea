"""What the kernel expects of a scene, and the conventions scenes share.

A scene is a Gymnasium ``Env`` (one robot) or a PettingZoo ``ParallelEnv`` (several), built
by a factory registered through ``ethogram_register_scenes``. The kernel never imports a
scene and a scene never imports a controller; the experiment runner joins them through these
conventions:

* **Robots.** A factory takes ``robots``: a mapping *agent prefix* -> ``(body name, count)``
  (the shorthand ``{body: count}`` means prefix = body name). Agents are named
  ``<prefix>_<i>`` (``pioneer_0``, ``r1_2``) in the order of the mapping.
* **Observations** are dicts of sensor readings keyed by observation key, plus the scene's
  event flags the behaviors need (``bump``...). **Actions** are wheel commands
  (``Command`` or a length-2 array, m/s) unless the scene was made with
  ``action_type="behavior"``.
* **Events.** ``infos[agent]["events"]`` is a tuple of event names that happened to that agent
  during the step (``"bump"``, ``"block_acquired"``, ``"delivered"``...); the runner counts them
  into per-trial metrics.
* **Trials.** One trial is one episode: ``reset(seed=...)`` then ``step`` until every agent is
  terminated or truncated.
* **Seeding** only through ``reset(seed=)``; the same seed gives bit-identical episodes.
* **Rendering.** ``render_mode="rgb_array"`` returns frames. A scene that can label robots
  with the behavior in control implements ``set_labels({agent: text})``.
* **Replay.** A scene that supports ``ethogram replay`` implements ``snapshot() -> dict``
  (plain data: every body's pose and whatever else drawing needs, small enough to record
  every cycle) and ``render_snapshot(snapshot, labels=None) -> np.ndarray`` (an RGB frame of
  that snapshot, without touching the simulation).
* **View.** A scene that ``ethogram view`` can draw implements ``drawing() -> dict``: the
  arena as vector shapes, in metres (``{"bounds": [x0, y0, x1, y1], "background": "#rrggbb",
  "shapes": [{"polygon": [[x, y], ...]} or {"circle": [x, y, r]}, each with "fill" and
  "solid"], "robots": {agent: {"color", "radius", "footprint", "parts", "rays"}}, "blocks":
  [{"color", "polygon" or "radius"}]}``, see :mod:`ethogram.runner.view`); its snapshots then
  carry ``"robots": {agent: [x, y, theta]}`` and, if it has blocks, ``"blocks": [[x, y,
  theta], ...]`` (``"touching": {agent: bool}`` outlines a robot in contact). A scene without
  ``drawing()`` is drawn as circles at the snapshots' poses.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = ["normalise_robots", "agent_names"]


def normalise_robots(robots: Mapping[str, Any]) -> dict[str, tuple[str, int]]:
    """``{prefix: (body, count)}`` from either that form or the ``{body: count}`` shorthand."""
    out: dict[str, tuple[str, int]] = {}
    for prefix, value in robots.items():
        if isinstance(value, int) and not isinstance(value, bool):
            body, count = prefix, value
        elif isinstance(value, Mapping):
            body, count = value.get("body", prefix), value.get("count", 1)
        else:
            body, count = value
        if not isinstance(count, int) or isinstance(count, bool) or count < 0:
            raise ValueError(f"robots.{prefix}: count must be a non-negative integer, got {count!r}")
        out[str(prefix)] = (str(body), int(count))
    return out


def agent_names(robots: Mapping[str, Any]) -> list[str]:
    """Agent names in order: ``<prefix>_<i>``."""
    return [f"{p}_{i}" for p, (_b, n) in normalise_robots(robots).items() for i in range(n)]
