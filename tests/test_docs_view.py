"""docs/view.md as written: every console line runs (on a short run of the demo's experiment
at ``runs/demo``), its panel example is a working hook, its errors are what the CLI prints,
and its screenshot is there."""

from __future__ import annotations

import json
import re
import shlex
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "view.md"
TEXT = PAGE.read_text(encoding="utf-8")


def blocks(kind: str) -> list[str]:
    return re.findall(rf"^```{kind}\n(.*?)^```", TEXT, re.M | re.S)


def console_lines() -> list[str]:
    """The page's ``ethogram view`` lines (its ``ethogram run`` line is the fixture's run)."""
    return [line[2:] for block in blocks("console") for line in block.splitlines()
            if line.startswith("$ ethogram view ")]


@pytest.fixture(scope="module")
def cwd(tmp_path_factory):
    """A folder with ``runs/demo``: the demo's experiment, shortened to three trials."""
    pytest.importorskip("ethogram_foraging")
    pytest.importorskip("ethogram_behavior_history")
    from ethogram import get_plugin_manager
    from ethogram.runner import run_experiment
    from ethogram.spec import ExperimentSpec

    folder = tmp_path_factory.mktemp("docs-view")
    demo = (ROOT / "docs" / "examples" / "demo.toml").read_text()
    for key, short in (("trials", "3"), ("max_cycles", "200"), ("snapshots", "[1, 2]"),
                       ("checkpoint_every", "1"), ("seeds", "[0]")):
        demo, n = re.subn(rf"^{key} = .*$", f"{key} = {short}", demo, flags=re.M)
        assert n == 1, f"docs/examples/demo.toml has no single {key} line"
    (folder / "demo.toml").write_text(demo)
    pm = get_plugin_manager()
    run_experiment(ExperimentSpec.from_toml(folder / "demo.toml", pm), pm,
                   folder / "runs" / "demo")
    return folder


def test_the_page_has_console_lines_to_run():
    assert [shlex.split(line)[:2] for line in console_lines()] == [["ethogram", "view"]] * 3
    run = re.search(r"^\$ (ethogram run .*?)\s+#", TEXT, re.M).group(1)
    assert run == "ethogram run docs/examples/demo.toml --out runs/demo"  # what the fixture runs


@pytest.mark.parametrize("line", [x for x in console_lines() if "--serve" not in x])
def test_console_line_writes_the_page(cwd, line, monkeypatch, capsys):
    from ethogram.cli import main

    argv = shlex.split(line)
    monkeypatch.chdir(cwd)
    assert main(argv[1:]) == 0  # in this process: the same command, without a Python start
    printed = capsys.readouterr().out
    path = cwd / printed.split(" (")[0]
    assert printed.strip().endswith("MB): open it in a browser")
    assert path.is_file() and path.read_text().startswith("<!DOCTYPE html>")
    expected = "runs/demo/view.html" if "--out" not in argv else argv[argv.index("--out") + 1]
    assert path == cwd / expected


@pytest.mark.parametrize("line", [x for x in console_lines() if "--serve" in x])
def test_console_line_serves_the_page(cwd, line):
    argv = shlex.split(line)
    server = subprocess.Popen([sys.executable, "-m", "ethogram", *argv[1:]], cwd=cwd,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first = server.stdout.readline()
        url = re.search(r"at (http://127\.0\.0\.1:\d+/) ", first)
        assert url, first + server.stderr.read()
        with urllib.request.urlopen(url.group(1), timeout=60) as response:
            page = response.read().decode()
        assert '"live":true' in page and "<title>demo" in page
        with urllib.request.urlopen(url.group(1) + "data.json", timeout=60) as response:
            assert json.loads(response.read())["run"]["done"] == 3
    finally:
        server.terminate()
        server.wait(timeout=30)


def test_documented_errors_are_what_the_cli_prints(cwd, monkeypatch, capsys):
    import socket

    from ethogram.cli import main

    monkeypatch.chdir(cwd)
    documented = blocks("text")[-1].splitlines()
    with socket.socket() as taken:  # the port taken: the message names the port and the fix
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        runs = [["view", "runs/demo", "--out", "runs/demo/view.png"],
                ["view", "runs/demo", "--port", "9"],
                ["view", "runs/demo", "--serve", "--port", str(port)]]
        for argv, expected in zip(runs, documented, strict=True):
            assert main(argv) == 2
            assert capsys.readouterr().err.strip() == expected.replace("8765", str(port))


def test_the_panel_example_is_a_working_hook(cwd):
    from ethogram import get_plugin_manager
    from ethogram.runner.view import run_data

    (code,) = blocks("python")
    namespace: dict = {}
    exec(compile(code, str(PAGE), "exec"), namespace)
    hook = namespace["ethogram_view_panels"]
    assert hook(cwd / "runs" / "demo", {}) is None  # the demo's learner keeps no "counts"
    run = cwd / "runs" / "demo"
    checkpoint = run / "checkpoints" / "seed-0-trial-0.json"
    data = json.loads(checkpoint.read_text())
    saved = checkpoint.read_text()
    data["learners"]["r1_0"] = {"mine": {"counts": {"a": 2, "b": 3}}}
    checkpoint.write_text(json.dumps(data))
    try:
        class Plugin:
            ethogram_view_panels = staticmethod(hook)

        pm = get_plugin_manager()
        pm.add_plugin(Plugin(), "mine")
        panels = [p for p in run_data(run, pm)["panels"] if p["plugin"] == "mine"]
        assert panels == [{"kind": "table", "title": "Choices made", "plugin": "mine",
                           "columns": ["trial", "learner", "choices"], "rows": [[0, "r1_0 mine", 5]]}]
    finally:
        checkpoint.write_text(saved)


def test_the_screenshot_is_in_the_docs():
    images = re.findall(r"!\[[^\]]*\]\((images/[^)]+)\)", TEXT)
    assert images == ["images/view-demo.png"]
    png = ROOT / "docs" / images[0]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "- [Looking at a run: `ethogram view`" in (ROOT / "README.md").read_text()
    assert "view.md" in (ROOT / "mkdocs.yml").read_text()
