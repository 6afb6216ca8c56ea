"""The docs of the forgiving CLI, the [log] table and check_scene show what the code does."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from ethogram.cli import main

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _blocks(page: str, lang: str) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```", (DOCS / page).read_text(), re.M | re.S)


def test_cli_page_shows_the_errors_the_cli_prints(capsys):
    shown = [line for block in _blocks("cli.md", "text") for line in block.splitlines()
             if "did you mean" in line]
    assert len(shown) == 2
    for line, argv in zip(shown, (["rnu"], ["run", "spec.toml", "--seed", "3"])):
        with pytest.raises(SystemExit):
            main(argv)
        assert capsys.readouterr().err.strip() == line


def test_log_table_of_the_experiments_page_validates(tmp_path, capsys):
    pytest.importorskip("ethogram_tensorboard")
    table = next(b for b in _blocks("experiments.md", "toml") if b.startswith("[log]"))
    spec = tmp_path / "demo.toml"
    spec.write_text((DOCS / "examples" / "demo.toml").read_text() + "\n" + table)
    assert main(["validate", str(spec)]) == 0
    documented = re.search(r"`(error: demo\.toml: log\.too: unknown key; did you\s+mean 'to'\?)",
                           (DOCS / "experiments.md").read_text()).group(1)
    spec.write_text(spec.read_text().replace("to = [", "too = ["))
    capsys.readouterr()
    assert main(["validate", str(spec)]) == 2
    err = capsys.readouterr().err.replace(str(spec), "demo.toml")
    assert err.startswith(" ".join(documented.split()))


def test_check_scene_example_of_the_testing_page_runs():
    block = next(b for b in _blocks("testing.md", "python") if "check_scene" in b)
    exec(compile(block, "docs/testing.md", "exec"), {})


def test_the_pictures_the_docs_show_exist():
    for page in ("experiments.md",):
        for image in re.findall(r"!\[[^\]]*\]\((images/[^)]+)\)", (DOCS / page).read_text()):
            assert (DOCS / image).is_file(), image


def test_help_examples_are_commands_of_the_cli():
    from ethogram.cli import COMMANDS, EXAMPLES

    lines = [line.split() for line in EXAMPLES.splitlines()[1:]]
    assert lines and all(words[0] == "ethogram" for words in lines)
    assert all(words[1] in COMMANDS for words in lines if words[1] != "COMMAND")
