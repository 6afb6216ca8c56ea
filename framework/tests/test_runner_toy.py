"""A small but real scene pair for the runner's tests, and the tests that they are real.

``toy_line`` is a PettingZoo ParallelEnv: robots on a segment, each carrying "blocks" from
wherever it is to a goal; ``toy_corridor`` is a Gymnasium Env: one robot walks to a goal.
Physics-free (x += speed * dt), seeded only through ``reset(seed=)``, with events, snapshots and
``render_snapshot``. Other runner test modules load this file by path (``load_toy()``) and
register :data:`PLUGIN` on a fresh plugin manager.
"""

from __future__ import annotations

import importlib.util
import sys
import textwrap
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import attrs
import gymnasium
import numpy as np
import pytest
from pettingzoo import ParallelEnv

from ethogram import Behavior, BehaviorKind, Command, Learner, hookimpl

DT = 0.1
PALETTE = [(230, 60, 60), (60, 160, 60), (60, 90, 230), (200, 160, 30), (160, 60, 200)]


def _label_colour(label: str | None) -> tuple[int, int, int]:
    if not label:
        return (255, 255, 255)
    return PALETTE[zlib.crc32(label.encode()) % len(PALETTE)]


def _draw(length: float, xs: Mapping[str, float], goal: float,
          labels: Mapping[str, str | None] | None) -> np.ndarray:
    width = int(length * 8) + 1
    rows = max(1, len(xs))
    frame = np.zeros((8 * rows, width, 3), dtype=np.uint8)
    frame[:, int(goal * 8)] = (255, 255, 0)
    for row, (agent, x) in enumerate(sorted(xs.items())):
        colour = _label_colour((labels or {}).get(agent))
        col = int(round(x * 8))
        frame[8 * row + 1:8 * row + 7, max(0, col - 2):col + 3] = colour
    return frame


class ToyLine(ParallelEnv):
    """Robots on a segment [0, length]; reaching ``goal`` delivers a block (+1) and respawns."""

    metadata: ClassVar[dict] = {"name": "toy_line_v0", "render_modes": ["rgb_array"]}

    def __init__(self, robots: Mapping[str, Any] = {"walker": ("walker", 1)},  # noqa: B006
                 length: float = 4.0, goal: float = 3.0, max_cycles: int = 60,
                 render_mode: str | None = None) -> None:
        from ethogram.scene import agent_names

        if not 0 < goal <= length:
            raise ValueError(f"goal must be in (0, length], got {goal}")
        self.possible_agents = agent_names(robots)
        self.agents: list[str] = []
        self.length, self.goal, self.max_cycles = float(length), float(goal), max_cycles
        self.render_mode = render_mode
        box = gymnasium.spaces.Box(-1e3, 1e3, shape=(1,), dtype=np.float64)
        self._obs_space = gymnasium.spaces.Dict(
            {"x": box, "bump": gymnasium.spaces.Discrete(2), "near": gymnasium.spaces.Discrete(2)})
        self._act_space = gymnasium.spaces.Box(-2.0, 2.0, shape=(2,), dtype=np.float64)
        self.x: dict[str, float] = {}

    def observation_space(self, agent):
        return self._obs_space

    def action_space(self, agent):
        return self._act_space

    def _obs(self, agent: str, bump: bool) -> dict[str, Any]:
        x = self.x[agent]
        return {"x": np.array([x]), "bump": int(bump), "near": int(abs(x - self.goal) < 0.5)}

    def reset(self, seed=None, options=None):
        rng = np.random.default_rng(seed)
        self.agents = list(self.possible_agents)
        self.x = {a: float(rng.uniform(0, self.goal)) for a in self.agents}
        self.cycle = 0
        return ({a: self._obs(a, False) for a in self.agents},
                {a: {"events": ()} for a in self.agents})

    def step(self, actions):
        self.cycle += 1
        obs, rewards, infos = {}, {}, {}
        for agent in self.agents:
            left, right = (float(v) for v in actions[agent])
            x = self.x[agent] + 0.5 * (left + right) * DT
            events: tuple[str, ...] = ()
            bump = False
            if x < 0 or x > self.length:
                x = min(max(x, 0.0), self.length)
                bump = True
                events += ("bump",)
            reward = 0.0
            if abs(x - self.goal) < 0.05:
                events += ("delivered",)
                reward = 1.0
                x = 0.0
            self.x[agent] = x
            obs[agent] = self._obs(agent, bump)
            rewards[agent] = reward
            infos[agent] = {"events": events}
        done = self.cycle >= self.max_cycles
        terms = dict.fromkeys(self.agents, False)
        truncs = dict.fromkeys(self.agents, done)
        if done:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def snapshot(self) -> dict[str, Any]:
        return {"x": dict(self.x), "length": self.length, "goal": self.goal}

    def render_snapshot(self, snapshot, labels=None) -> np.ndarray:
        return _draw(snapshot["length"], snapshot["x"], snapshot["goal"], labels)

    def render(self):
        return self.render_snapshot(self.snapshot())


class ToyCorridor(gymnasium.Env):
    """One robot in a corridor; reaching the goal ends the episode (+1, −0.01 a step)."""

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"]}

    def __init__(self, robots: Mapping[str, Any] | None = None, length: float = 3.0,
                 max_cycles: int = 80, render_mode: str | None = None) -> None:
        self.length, self.max_cycles, self.render_mode = float(length), max_cycles, render_mode
        self.observation_space = gymnasium.spaces.Dict(
            {"x": gymnasium.spaces.Box(0, 1e3, shape=(1,), dtype=np.float64),
             "bump": gymnasium.spaces.Discrete(2), "near": gymnasium.spaces.Discrete(2)})
        self.action_space = gymnasium.spaces.Box(-2.0, 2.0, shape=(2,), dtype=np.float64)
        self.x = 0.0

    def _obs(self, bump: bool) -> dict[str, Any]:
        return {"x": np.array([self.x]), "bump": int(bump),
                "near": int(self.length - self.x < 0.5)}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x = float(self.np_random.uniform(0.5, 1.0))
        self.cycle = 0
        return self._obs(False), {"events": ()}

    def step(self, action):
        self.cycle += 1
        left, right = (float(v) for v in action)
        x = self.x + 0.5 * (left + right) * DT
        bump = x < 0
        self.x = max(x, 0.0)
        events = ("bump",) if bump else ()
        terminated = self.x >= self.length
        if terminated:
            events += ("goal",)
        reward = 1.0 if terminated else -0.01
        return (self._obs(bump), reward, terminated, self.cycle >= self.max_cycles,
                {"events": events})

    def snapshot(self) -> dict[str, Any]:
        return {"x": {"walker_0": self.x}, "length": self.length, "goal": self.length}

    def render_snapshot(self, snapshot, labels=None) -> np.ndarray:
        return _draw(snapshot["length"], snapshot["x"], snapshot["goal"], labels)


# --- behaviors and a learner ------------------------------------------------------------------


@attrs.define
class Forward(Behavior):
    """Task: walk forward at a speed jittered per trial (so behaviors use their generator)."""

    name: ClassVar[str] = "toy_forward"
    symbol: ClassVar[str] = "F"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK
    speed: float = 1.0
    jitter: float = 0.3
    _now: float = attrs.field(init=False, default=1.0)

    def reset(self, rng):
        self._now = self.speed + float(rng.uniform(-self.jitter, self.jitter))

    def command(self, observation):
        return Command(self._now, self._now)


@attrs.define
class Back(Behavior):
    """Maintenance: back off after a bump."""

    name: ClassVar[str] = "toy_back"
    symbol: ClassVar[str] = "B"
    kind: ClassVar[BehaviorKind] = BehaviorKind.MAINTENANCE

    def applicable(self, observation):
        return bool(observation.get("bump", 0))

    def command(self, observation):
        return Command(-1.0, -1.0)


@attrs.define
class Dash(Behavior):
    """Alternative: rush (faster), for a preset time."""

    name: ClassVar[str] = "toy_dash"
    symbol: ClassVar[str] = "D"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    duration: float | None = 0.5

    def command(self, observation):
        return Command(2.0, 2.0)


@attrs.define
class Wait(Behavior):
    """Alternative: stand still, for a preset time."""

    name: ClassVar[str] = "toy_wait"
    symbol: ClassVar[str] = "W"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    duration: float | None = 0.5

    def command(self, observation):
        return Command(0.0, 0.0)


@attrs.define
class Tally(Learner):
    """Chooses the option with the best mean reward so far (ties: random); plain-data state."""

    name: ClassVar[str] = "toy_tally"
    explore: float = 0.2
    _rng: Any = attrs.field(init=False, default=None)
    sums: dict = attrs.field(init=False, factory=dict)
    counts: dict = attrs.field(init=False, factory=dict)
    _last: str | None = attrs.field(init=False, default=None)

    def reset(self, rng):
        self._rng, self.sums, self.counts, self._last = rng, {}, {}, None

    def choose(self, observation):
        if self._rng.random() < self.explore:
            option = self.options[int(self._rng.integers(len(self.options)))]
        else:
            means = [self.sums.get(o, 0.0) / max(1, self.counts.get(o, 0)) for o in self.options]
            option = self.options[int(np.argmax(means))]
        self.counts[option] = self.counts.get(option, 0) + 1
        self._last = option
        self.last_criterion = "tally"
        return option

    def feedback(self, reward=0.0, *, failure=False):
        if self._last is not None:
            self.sums[self._last] = self.sums.get(self._last, 0.0) + reward

    def state_dict(self):
        return {"sums": dict(self.sums), "counts": dict(self.counts), "last": self._last,
                "rng": self._rng.bit_generator.state}

    def load_state_dict(self, state):
        self.sums = {k: float(v) for k, v in state["sums"].items()}
        self.counts = {k: int(v) for k, v in state["counts"].items()}
        self._last = state["last"]
        self._rng.bit_generator.state = state["rng"]


class PLUGIN:
    """The inline test plugin: scenes, behaviors, a learner, and recorded hook calls."""

    calls: ClassVar[list] = []

    @staticmethod
    @hookimpl
    def ethogram_register_scenes(registry):
        registry.add(ToyLine, name="toy_line")
        registry.add(ToyCorridor, name="toy_corridor")

    @staticmethod
    @hookimpl
    def ethogram_register_behaviors(registry):
        for cls in (Forward, Back, Dash, Wait):
            registry.add(cls)

    @staticmethod
    @hookimpl
    def ethogram_register_learners(registry):
        registry.add(Tally)


ROBOT_TOML = """
[robot]
name = "walker"
control_period = 0.1

[behaviors.back]
type = "toy_back"
[behaviors.forward]
type = "toy_forward"
[behaviors.dash]
type = "toy_dash"
[behaviors.wait]
type = "toy_wait"

[arbiter]
type = "subsumption"
layers = ["back", "dash", "wait", "forward"]

[learners.pick]
type = "random_choice"
options = ["observe", "dash", "wait"]
when = "maintenance"
"""

LINE_TOML = """
[experiment]
name = "toy"
trials = {trials}
seeds = [0, 1]
max_cycles = 60

[scene]
type = "toy_line"
length = 4.0
goal = 3.0

[robots.walker]
spec = "walker.toml"
count = 2
"""

CORRIDOR_TOML = """
[experiment]
name = "corridor"
trials = 4
seeds = [3]

[scene]
type = "toy_corridor"

[robots.walker]
spec = "walker.toml"
count = 1
"""


def write_specs(directory: Path, trials: int = 6, extra: str = "") -> Path:
    """Write walker.toml, line.toml (+ ``extra``) and corridor.toml; returns line.toml."""
    (directory / "walker.toml").write_text(ROBOT_TOML)
    (directory / "corridor.toml").write_text(CORRIDOR_TOML)
    path = directory / "line.toml"
    path.write_text(LINE_TOML.format(trials=trials) + textwrap.dedent(extra))
    return path


def toy_pm():
    """A plugin manager with the built-ins and this toy plugin (picklable by reference)."""
    from ethogram.plugins import get_plugin_manager

    pm = get_plugin_manager(load_entrypoints=False, environ={})
    pm.add_plugin(PLUGIN, "toy", distribution="toy-tests", version="1.0")
    return pm


def load_toy():
    """This module, loaded by path (test modules are not importable by name here)."""
    name = "ethogram_runner_toy"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, Path(__file__))
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


# --- the toys are real ------------------------------------------------------------------------


def test_toy_line_passes_the_pettingzoo_parallel_api_test():
    from pettingzoo.test import parallel_api_test

    parallel_api_test(ToyLine(robots={"walker": ("walker", 2)}), num_cycles=30)


def test_toy_corridor_passes_gymnasium_env_checker():
    from gymnasium.utils.env_checker import check_env

    check_env(ToyCorridor(), skip_render_check=True)


@pytest.mark.parametrize("cls", [Forward, Back, Dash, Wait])
def test_toy_behaviors_conform(cls):
    from ethogram.testing import check_behavior

    check_behavior(cls)


def test_toy_learner_conforms():
    from ethogram.testing import check_learner

    check_learner(Tally)
