"""The CLI forgives and never guesses: did-you-mean, no abbreviations, a help that teaches."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from ethogram.cli import COMMANDS, build_parser, main

ROOT = Path(__file__).resolve().parents[2]


def _fails(capsys, argv):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: "), err
    return err.strip()


def test_a_misspelt_command_gets_did_you_mean(capsys):
    assert _fails(capsys, ["rnu", "x.toml"]) == (
        "error: ethogram: unknown command 'rnu' (did you mean 'run'?); "
        "'ethogram --help' lists the commands")


def test_an_unknown_command_far_from_any_gets_the_list(capsys):
    err = _fails(capsys, ["frobnicate"])
    assert "did you mean" not in err and "'ethogram --help' lists the commands" in err


def test_an_abbreviated_option_is_not_taken_for_the_long_one(capsys):
    err = _fails(capsys, ["run", "spec.toml", "--seed", "3"])
    assert err == ("error: ethogram run: unrecognized arguments: --seed 3 (did you mean "
                   "'--seeds'?); 'ethogram run --help' lists what it takes")


def test_no_parser_of_the_cli_abbreviates():
    parser = build_parser()
    assert not parser.allow_abbrev
    assert all(not p.allow_abbrev for p in parser.subcommands.values())
    assert set(parser.subcommands) == set(COMMANDS)


def test_every_argument_parser_in_the_repository_turns_abbreviations_off():
    sources = [*ROOT.glob("framework/ethogram/**/*.py"), *ROOT.glob("plugins/*/ethogram_*/**/*.py")]
    calls = [(p, m.start()) for p in sources
             for m in re.finditer(r"ArgumentParser\(", p.read_text())]
    assert calls
    lax = [f"{p.relative_to(ROOT)}" for p, at in calls
           if "allow_abbrev=False" not in p.read_text()[at:at + 200]
           and "class Parser(argparse.ArgumentParser)" not in p.read_text()[at - 40:at + 40]]
    assert lax == []


def test_help_lists_every_command_on_one_line_and_an_example(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    for name, (help_text, _a, _r) in COMMANDS.items():
        assert re.search(rf"^    {name} +{re.escape(help_text)}$", out, re.M), name
    assert "examples:\n  ethogram " in out
