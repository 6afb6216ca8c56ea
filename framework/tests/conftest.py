"""Shared test components: a tiny behavior repertoire registered by an inline plugin."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from typing import ClassVar

import attrs
import pytest

from ethogram import Behavior, BehaviorKind, Command, hookimpl


@attrs.define
class Forward(Behavior):
    name: ClassVar[str] = "forward"
    symbol: ClassVar[str] = "S"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK
    speed: float = 0.2

    def command(self, observation):
        return Command(self.speed, self.speed)


@attrs.define
class Seek(Behavior):
    """Only has an output when it sees something (like P2's Searching-block)."""

    name: ClassVar[str] = "seek"
    symbol: ClassVar[str] = "S"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK

    def command(self, observation):
        return Command(0.1, 0.2) if observation.get("seen") else None


@attrs.define
class Avoid(Behavior):
    name: ClassVar[str] = "avoid"
    symbol: ClassVar[str] = "A"
    kind: ClassVar[BehaviorKind] = BehaviorKind.MAINTENANCE
    threshold: float = 0.5

    def applicable(self, observation):
        return observation.get("near", 1.0) < self.threshold

    def command(self, observation):
        return Command(-0.1, 0.1)


@attrs.define
class Rest(Behavior):
    name: ClassVar[str] = "rest"
    symbol: ClassVar[str] = "R"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    duration: float | None = 0.5

    def command(self, observation):
        return Command(0.0, 0.0)


@attrs.define
class Wiggle(Behavior):
    name: ClassVar[str] = "wiggle"
    symbol: ClassVar[str] = "T"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    duration: float | None = 1.0

    def command(self, observation):
        return Command(0.05, -0.05)


class TestBehaviors:
    """Inline plugin: registered into a fresh plugin manager per test."""

    @staticmethod
    @hookimpl
    def ethogram_register_behaviors(registry):
        for cls in (Forward, Seek, Avoid, Rest, Wiggle):
            registry.add(cls)


@pytest.fixture
def pm(ethogram_pm):
    ethogram_pm.add_plugin(TestBehaviors, "test-behaviors")
    return ethogram_pm


#: the runner tests' toy scenes, behaviors and learner (also loadable as a plugin file)
TOY_FILE = Path(__file__).with_name("test_runner_toy.py")


def load_toy():
    """The toy module, imported once under a stable name (workers unpickle by that name)."""
    name = "ethogram_runner_toy"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, TOY_FILE)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]
