"""A pip-installed plugin that raises at import is listed as broken; the CLI keeps working."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest


@pytest.fixture(scope="module")
def env_with_broken_plugin(tmp_path_factory):
    root = tmp_path_factory.mktemp("broken")
    src = root / "src"
    (src / "ethogram_broken").mkdir(parents=True)
    (src / "pyproject.toml").write_text(textwrap.dedent("""
        [build-system]
        requires = ["setuptools>=64"]
        build-backend = "setuptools.build_meta"

        [project]
        name = "ethogram-broken"
        version = "0.0.1"

        [project.entry-points."ethogram.plugins"]
        broken = "ethogram_broken._plugin"

        [tool.setuptools]
        packages = ["ethogram_broken"]
    """))
    (src / "ethogram_broken" / "__init__.py").write_text("")
    (src / "ethogram_broken" / "_plugin.py").write_text(
        "raise ImportError('needs libfoo, which is not installed')\n")
    target = root / "site-packages"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--no-build-isolation", "--disable-pip-version-check", "--target",
                    str(target), str(src)], check=True, capture_output=True)
    return {**os.environ, "PYTHONPATH": str(target)}


def ethogram(env, *args):
    return subprocess.run([sys.executable, "-m", "ethogram", *args], env=env,
                          capture_output=True, text=True)


def test_listed_as_broken_with_its_error(env_with_broken_plugin):
    out = ethogram(env_with_broken_plugin, "plugins", "--json")
    assert out.returncode == 0, out.stderr
    info = {p["name"]: p for p in json.loads(out.stdout)}["broken"]
    assert info["status"] == "broken"
    assert info["distribution"] == "ethogram-broken"
    assert info["error"] == "ImportError: needs libfoo, which is not installed"
    table = ethogram(env_with_broken_plugin, "plugins")
    assert table.returncode == 0
    assert "broken: ImportError: needs libfoo" in table.stdout


def test_strict_mode_is_fatal_with_one_line(env_with_broken_plugin):
    out = ethogram({**env_with_broken_plugin, "ETHOGRAM_STRICT_PLUGINS": "1"}, "plugins")
    assert out.returncode == 2
    assert out.stderr.startswith("error: plugin 'broken' is broken: ImportError: needs libfoo")
    assert "Traceback" not in out.stderr


def test_blocking_it_hides_it(env_with_broken_plugin):
    out = ethogram({**env_with_broken_plugin, "ETHOGRAM_BLOCK_PLUGINS": "broken"},
                   "plugins", "--json")
    info = {p["name"]: p for p in json.loads(out.stdout)}["broken"]
    assert info["status"] == "blocked"
