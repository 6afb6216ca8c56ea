"""Docs are built in strict mode, and every hook is documented and exercised by a test."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from ethogram import hookspecs

ROOT = Path(__file__).resolve().parents[1]
HOOKS = sorted(n for n in dir(hookspecs) if n.startswith("ethogram_"))


def test_mkdocs_builds_in_strict_mode(tmp_path):
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict",
                          "-f", str(ROOT / "mkdocs.yml"), "-d", str(tmp_path / "site")],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


@pytest.mark.parametrize("hook", HOOKS)
def test_hook_is_documented(hook):
    reference = (ROOT / "docs" / "hooks.md").read_text()
    assert re.search(rf"^### `{hook}\(", reference, re.M), f"{hook} is not in docs/hooks.md"


def _test_sources():
    roots = [ROOT / "tests", ROOT / "framework" / "tests", *ROOT.glob("plugins/*/tests")]
    for root in roots:
        for path in root.rglob("test_*.py"):
            if path.name != "test_docs.py":
                yield path.read_text()


@pytest.mark.parametrize("hook", HOOKS)
def test_hook_is_exercised_by_a_test(hook):
    assert any(hook in text for text in _test_sources()), f"no test implements/calls {hook}"


def test_documented_validation_error_is_what_the_cli_prints(tmp_path):
    example = ROOT / "docs" / "examples" / "ethogram-spin"
    tutorial = (ROOT / "docs" / "tutorial.md").read_text()
    documented = re.search(r"^error: robot\.toml: behaviors\.spin\.sped: .*$", tutorial, re.M)
    assert documented, "the tutorial shows the 'sped' error"
    from ethogram import get_plugin_manager
    from ethogram.errors import SpecError
    from ethogram.spec import RobotSpec

    sys.path.insert(0, str(example))
    try:
        import importlib

        plugin = importlib.import_module("ethogram_spin._plugin")
        pm = get_plugin_manager(load_entrypoints=False, environ={})
        pm.add_plugin(plugin, "spin")
        bad = tmp_path / "robot.toml"
        bad.write_text((example / "robot.toml").read_text().replace("speed = 0.05", "sped = 0.05"))
        with pytest.raises(SpecError) as err:
            RobotSpec.from_toml(bad).build(pm)
    finally:
        sys.path.remove(str(example))
    assert f"error: {err.value}".replace(str(bad), "robot.toml") == documented.group(0)


def test_a_broken_anchor_fails_the_strict_build(tmp_path):
    """The repository's mkdocs.yml validation settings make a link to a missing section fatal
    (the "scene conventions" link of docs/experiments.md pointed at a page without one)."""
    import yaml

    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "index.md").write_text("# Home\n\nSee [the scenes](other.md#scenes).\n")
    (docs / "other.md").write_text("# Other\n\n## Robots\n")
    (tmp_path / "mkdocs.yml").write_text(yaml.safe_dump({
        "site_name": "t", "docs_dir": "docs", "strict": True,
        "validation": config["validation"], "nav": ["index.md", "other.md"]}))
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict",
                          "-f", str(tmp_path / "mkdocs.yml"), "-d", str(tmp_path / "site")],
                         capture_output=True, text=True)
    assert out.returncode != 0 and "#scenes" in out.stderr, out.stderr
