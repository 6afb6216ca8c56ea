"""The scene factory registered as ``foraging``: typed keyword parameters for experiment specs.

``foraging_v0.parallel_env(**kwargs)`` is the PettingZoo entry point; this factory is the same
env with its parameters spelled out, so that an experiment spec's ``[scene]`` table is checked
by name and type before anything runs (``ethogram.params``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = ["foraging"]


def foraging(
    arena: str = "pen-multi",
    robots: Mapping[str, Any] | None = None,
    max_cycles: int = 3000,
    render_mode: str | None = None,
    control_period: float = 0.1,
    substeps: int = 2,
    action_type: str = "wheels",
    reward_delivery: float = 1.0,
    respawn: str = "start",
    respawn_delay: float = 5.0,
    rescue_after: float = 30.0,
    end_on_delivery: str = "",
    repertoires: dict[str, list[str]] | None = None,
    render_width: int = 480,
    block_places: list[list[float]] | None = None,
):
    """The ``foraging_v0`` ParallelEnv (arguments: see :mod:`ethogram_foraging.foraging_v0`)."""
    from ethogram_foraging._env import ForagingEnv

    return ForagingEnv(arena=arena, robots=robots, max_cycles=max_cycles,
                       render_mode=render_mode, control_period=control_period,
                       substeps=substeps, action_type=action_type,
                       reward_delivery=reward_delivery, respawn=respawn,
                       respawn_delay=respawn_delay, rescue_after=rescue_after,
                       end_on_delivery=end_on_delivery,
                       repertoires=repertoires, render_width=render_width,
                       block_places=block_places)
