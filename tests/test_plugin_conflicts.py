"""Two pip-installed plugins registering one name: visible, never silent, nothing else lost.

The distribution ``ethogram-aacollide`` installed here has three entry points, named to load
before the shipped plugins (entry points load alphabetically, which used to decide): one
registers a behavior ``avoidance`` (the foraging plugin ships one), one an arena ``pen-multi``
(the arenas distribution ships one), and one calls ``sys.exit()`` at import.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "docs" / "examples" / "demo.toml"


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    root = tmp_path_factory.mktemp("collide")
    src = root / "src"
    package = src / "ethogram_aacollide"
    package.mkdir(parents=True)
    (src / "pyproject.toml").write_text(textwrap.dedent("""
        [build-system]
        requires = ["setuptools>=64"]
        build-backend = "setuptools.build_meta"

        [project]
        name = "ethogram-aacollide"
        version = "0.0.1"

        [project.entry-points."ethogram.plugins"]
        aacollide = "ethogram_aacollide:Behaviors"
        aaarena = "ethogram_aacollide:Arenas"
        aaexit = "ethogram_aacollide.quits"

        [tool.setuptools]
        packages = ["ethogram_aacollide"]

        [tool.setuptools.package-data]
        ethogram_aacollide = ["*.toml"]
    """))
    (package / "__init__.py").write_text(textwrap.dedent('''
        from pathlib import Path
        from typing import ClassVar

        from ethogram import Behavior, BehaviorKind, Command, hookimpl


        class Avoidance(Behavior):
            name: ClassVar[str] = "avoidance"
            symbol: ClassVar[str] = "A"
            kind: ClassVar[BehaviorKind] = BehaviorKind.MAINTENANCE

            def command(self, observation):
                return Command(0.0, 0.0)


        class Sidestep(Avoidance):
            name: ClassVar[str] = "sidestep"


        class Behaviors:
            @staticmethod
            @hookimpl
            def ethogram_register_behaviors(registry):
                registry.add(Avoidance)
                registry.add(Sidestep)


        class Arenas:
            @staticmethod
            @hookimpl
            def ethogram_register_arenas(registry):
                registry.add(Path(__file__).with_name("pen.toml"), name="pen-multi")
    '''))
    (package / "quits.py").write_text("import sys\nsys.exit(3)\n")
    shipped = (ROOT / "arenas" / "ethogram_arenas" / "data" / "pen-multi.toml").read_text()
    (package / "pen.toml").write_text(shipped.replace('name = "pen-multi"', 'name = "fake"'))
    target = root / "site-packages"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--no-build-isolation", "--disable-pip-version-check", "--target",
                    str(target), str(src)], check=True, capture_output=True)
    path = os.pathsep.join(p for p in (str(target), os.environ.get("PYTHONPATH")) if p)
    return {**os.environ, "PYTHONPATH": path}


def ethogram(env, *args):
    return subprocess.run([sys.executable, "-m", "ethogram", *map(str, args)], env=env,
                          capture_output=True, text=True, cwd=ROOT)


def test_plugins_lists_both_providers_as_a_conflict_and_withdraws_nothing(env):
    out = ethogram(env, "plugins", "--json")
    assert out.returncode == 0, out.stderr
    infos = {p["name"]: p for p in json.loads(out.stdout)}
    assert infos["aacollide"]["conflicts"] == {"behavior": ["avoidance"]}
    assert infos["foraging"]["conflicts"] == {"behavior": ["avoidance"]}
    assert infos["aaarena"]["conflicts"] == {"arena": ["pen-multi"]}
    assert infos["foraging"]["status"] == infos["aacollide"]["status"] == "ok"
    # the rest of each plugin stays: foraging's scene and other behaviors, aacollide's sidestep
    assert "foraging" in infos["foraging"]["components"]["scene"]
    assert "searching_block" in infos["foraging"]["components"]["behavior"]
    assert infos["aacollide"]["components"]["behavior"] == ["avoidance", "sidestep"]
    table = ethogram(env, "plugins")
    assert table.returncode == 0
    assert ("conflict: behavior 'avoidance' is provided by aacollide (ethogram-aacollide) and "
            "foraging (ethogram-foraging); the bare name is an error: write "
            "ethogram-aacollide:avoidance or ethogram-foraging:avoidance, or block one plugin "
            "with ETHOGRAM_BLOCK_PLUGINS") in table.stdout


def test_using_the_contested_name_is_one_line_naming_both_distributions(env, tmp_path):
    out = ethogram(env, "validate", DEMO)
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    assert "behavior 'avoidance' is provided by 2 plugins" in out.stderr
    assert "(distribution ethogram-foraging)" in out.stderr
    assert "(distribution ethogram-aacollide)" in out.stderr
    assert "'ethogram-foraging:avoidance'" in out.stderr
    assert "ETHOGRAM_BLOCK_PLUGINS=aacollide" in out.stderr


def test_the_contested_arena_is_an_error_not_a_silent_substitute(env):
    code = ("from ethogram_world2d.arena import Arena\n"
            "from ethogram.errors import UserError\n"
            "try:\n    Arena.named('pen-multi')\nexcept UserError as e:\n    print(e)\n"
            "print(Arena.named('ethogram-arenas:pen-multi').name)\n")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    first, second = out.stdout.splitlines()
    assert first.startswith("arena 'pen-multi' is provided by 2 plugins") and \
        "ethogram-aacollide" in first and "ethogram-arenas" in first
    assert second == "pen-multi"


def test_blocking_one_provider_chooses_the_other(env):
    blocked = {**env, "ETHOGRAM_BLOCK_PLUGINS": "aacollide,aaarena"}
    out = ethogram(blocked, "validate", DEMO)
    assert out.returncode == 0, out.stderr
    assert "ok (experiment 'demo'" in out.stdout


def test_a_plugin_calling_sys_exit_at_import_is_listed_as_broken(env):
    out = ethogram(env, "plugins", "--json")
    assert out.returncode == 0, out.stderr
    info = {p["name"]: p for p in json.loads(out.stdout)}["aaexit"]
    assert info["status"] == "broken"
    assert info["error"] == "SystemExit: called sys.exit(3)"
