"""The examples of docs/world2d.md (placing many robots / arrays, physics profiles, the floor
plan) and the swarm-family command of docs/arenas.md run as written."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from ethogram_world2d import Arena, swarm

DOCS = Path(__file__).resolve().parents[3] / "docs"


def _section(page: str, heading: str) -> str:
    path = DOCS / page
    if not path.is_file():
        pytest.skip("not in a source checkout")
    text = path.read_text()
    start = text.index(heading)
    return text[start:text.find("\n## ", start + len(heading))]


def test_placing_many_robots_example_runs():
    block = re.search(r"```python\n(.*?)```", _section("world2d.md", "## Placing many robots"),
                      re.S).group(1)
    exec(compile(block, "docs/world2d.md", "exec"), {})


def test_swarm_family_command_of_the_arena_page(tmp_path, capsys):
    line = next(line for line in _section("arenas.md", "## The catalogue").splitlines()
                if line.startswith("$ python -m ethogram_world2d.swarm"))
    args, target = line[2:].split(" > ")
    assert swarm.main(shlex.split(args)[3:]) == 0
    (tmp_path / target).write_text(capsys.readouterr().out)
    arena = Arena.from_toml(tmp_path / target)
    assert arena.name == "swarm-20" and arena.width == 20.0
    assert len(arena.regions_of("home")) == 4 and len(arena.blocks) == 80


def test_swarm_family_rejects_bad_parameters(capsys):
    with pytest.raises(SystemExit) as exit_:
        swarm.main(["--side", "20", "--homes", "3"])
    assert exit_.value.code == 2
    assert capsys.readouterr().err == ("error: homes: expected a square number (1, 4, 9...), "
                                       "got 3\n")


def test_physics_profiles_example_runs():
    block = re.search(r"```python\n(.*?)```", _section("world2d.md", "## Physics profiles"),
                      re.S).group(1)
    exec(compile(block, "docs/world2d.md", "exec"), {})


def test_floor_plan_example_runs():
    block = re.search(r"```python\n(.*?)```",
                      _section("world2d.md", "## Inside the world: the floor plan"), re.S).group(1)
    exec(compile(block, "docs/world2d.md", "exec"), {})
