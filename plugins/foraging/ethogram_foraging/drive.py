"""Drive ``foraging_v0`` with ethogram controllers built from robot specs — without the runner.

The experiment runner (``ethogram run``) is the way to run experiments; this module is the
small loop the evidence script, the benchmark and the tests share, and it records what the
runner does not: which behavior had control each cycle, per agent.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs
import numpy as np

from ethogram import Controller
from ethogram.spec import RobotSpec

__all__ = ["DEFAULT_SPECS", "build_controllers", "Episode", "run_episode"]

#: robot spec per agent prefix used when none is given
DEFAULT_SPECS = {"pioneer": "pioneer-forager", "r1": "r1-wanderer"}


def build_controllers(env: Any, specs: Mapping[str, str] | None = None, seed: int = 0,
                      pm: Any = None) -> dict[str, Controller]:
    """One controller per agent of ``env``, from the robot spec of its prefix."""
    from ethogram.plugins import get_plugin_manager

    pm = pm or get_plugin_manager()
    specs = dict(DEFAULT_SPECS) | dict(specs or {})
    parsed: dict[str, RobotSpec] = {}
    controllers = {}
    rngs = np.random.default_rng(seed).spawn(len(env.possible_agents))
    for agent, rng in zip(env.possible_agents, rngs, strict=True):
        prefix = agent.rsplit("_", 1)[0]
        if prefix not in specs:
            raise KeyError(f"no robot spec for agent {agent!r}; give specs={{{prefix!r}: ...}}")
        spec = parsed.get(prefix)
        if spec is None:
            spec = parsed[prefix] = RobotSpec.from_toml(pm.robots.get(specs[prefix]))
        controller = spec.build(pm, name=agent)
        controller.reset(rng)
        controllers[agent] = controller
    return controllers


@attrs.define
class Episode:
    """What one closed-loop episode did."""

    cycles: int = 0
    #: deliveries by agent
    deliveries: dict[str, int] = attrs.field(factory=dict)
    #: cycles each agent's behaviors had control: agent -> behavior -> cycles
    control: dict[str, dict[str, int]] = attrs.field(factory=dict)
    #: cycle of each delivery, by agent
    delivery_cycles: dict[str, list[int]] = attrs.field(factory=dict)
    #: event counts by agent
    events: dict[str, dict[str, int]] = attrs.field(factory=dict)
    #: trace symbols by agent, one per cycle (when ``symbols=True``)
    symbols: dict[str, list[str]] = attrs.field(factory=dict)


def run_episode(env: Any, controllers: Mapping[str, Controller], seed: int,
                frames: list | None = None, frame_every: int = 10,
                symbols: bool = False, options: Mapping[str, Any] | None = None) -> Episode:
    """Reset ``env`` with ``seed`` (and ``options``) and drive it with ``controllers`` until
    the episode ends; ``frames`` collects an RGB frame every ``frame_every`` cycles."""
    obs, _ = env.reset(seed=seed, options=options)
    for c in controllers.values():
        c.begin_trial(0)
    agents = list(env.agents)
    episode = Episode(deliveries=dict.fromkeys(agents, 0),
                      control={a: {} for a in agents},
                      delivery_cycles={a: [] for a in agents},
                      events={a: {} for a in agents},
                      symbols={a: [] for a in agents})
    items = [(a, controllers[a], episode.control[a], episode.events[a], episode.symbols[a])
             for a in agents]
    cycle = 0
    while env.agents:
        actions = {}
        for agent, controller, control, _ev, syms in items:
            actions[agent] = controller.act(obs[agent])
            winner = controller.trace.behavior
            control[winner] = control.get(winner, 0) + 1
            if symbols:
                syms.append(controller.trace.symbol)
        obs, rewards, _term, _trunc, infos = env.step(actions)
        cycle += 1
        for agent, _c, _control, counts, _s in items:
            for name in infos[agent]["events"]:
                counts[name] = counts.get(name, 0) + 1
                if name == "delivered":
                    episode.deliveries[agent] += 1
                    episode.delivery_cycles[agent].append(cycle)
        if frames is not None and cycle % frame_every == 0:
            env.set_labels({a: controllers[a].trace.symbol for a in agents})
            frames.append(env.world.render("rgb_array"))
    episode.cycles = cycle
    return episode
