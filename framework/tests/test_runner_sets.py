"""``--set`` paths: syntax, every section, shorthands, and one-line errors with suggestions."""

from __future__ import annotations

from pathlib import Path

import pytest

from ethogram.cli import main
from ethogram.errors import UserError
from ethogram.runner import commands
from ethogram.runner.overrides import apply_overrides, parse_set, split_values, valid_paths
from ethogram.runner.sweep import PluginFile
from ethogram.spec import ExperimentSpec

from .conftest import TOY_FILE, load_toy

toy = load_toy()


@pytest.fixture
def pm(ethogram_pm):
    ethogram_pm.add_plugin(toy.PLUGIN, "toy", distribution="toy-tests", version="1.0")
    return ethogram_pm


@pytest.fixture
def spec(tmp_path, pm):
    return ExperimentSpec.from_toml(toy.write_specs(tmp_path), pm)


@pytest.mark.parametrize(("text", "path", "values"), [
    ("learner.deletion=10,25,50", "learner.deletion", [10, 25, 50]),
    ("scene.goal=1.5", "scene.goal", [1.5]),
    ("scene.arena=pen-b,pen-multi", "scene.arena", ["pen-b", "pen-multi"]),
    ('arbiter.layers=["a", "b"],["b", "a"]', "arbiter.layers", [["a", "b"], ["b", "a"]]),
    ("behaviors.x.flag=true", "behaviors.x.flag", [True]),
    ('scene.name="a,b"', "scene.name", ["a,b"]),
])
def test_set_values_are_toml_or_strings(text, path, values):
    assert parse_set(text) == (path, values)


def test_split_values_respects_brackets_and_quotes():
    assert split_values('[1, 2],"x,y",{a = 1, b = 2}') == ['[1, 2]', '"x,y"', '{a = 1, b = 2}']


@pytest.mark.parametrize("text", ["learner.deletion", "=3", "scene.goal=", "scene.goal=1,,2"])
def test_malformed_set_is_refused(text):
    with pytest.raises(UserError, match="--set"):
        parse_set(text)


def test_every_section_can_be_set(spec, pm):
    new = apply_overrides(spec, {
        "experiment.trials": 9, "scene.goal": 2.0, "robots.walker.count": 3,
        "robots.walker.behaviors.forward.speed": 0.5, "behaviors.dash.duration": 1.5,
        "robots.walker.robot.control_period": 0.2, "learners.pick.type": "toy_tally",
        "learner.explore": 0.5, "arbiter.layers": ["back", "wait", "dash", "forward"],
        "record.checkpoint_every": 3,
    }, pm)
    rs = new.robots["walker"].spec
    assert new.trials == 9 and new.scene.params["goal"] == 2.0 and new.robots["walker"].count == 3
    assert rs.behaviors["forward"].params["speed"] == 0.5
    assert rs.behaviors["dash"].params["duration"] == 1.5
    assert rs.control_period == 0.2
    ref, options, when = rs.learners["pick"]
    assert (ref.type, dict(ref.params), options) == ("toy_tally", {"explore": 0.5},
                                                     ("observe", "dash", "wait"))
    assert rs.arbiter.params["layers"] == ["back", "wait", "dash", "forward"]
    assert new.record["checkpoint_every"] == 3
    assert spec.robots["walker"].spec.behaviors["forward"].params == {}  # the original is intact


@pytest.mark.parametrize(("path", "message"), [
    ("learner.explor", "unknown parameter of learner"),
    ("robots.walkr.count", "no robot group 'walkr'.*did you mean 'robots.walker.count'"),
    ("scene.gaol", "scene.gaol: unknown parameter of scene 'toy_line'; did you mean 'goal'"),
    ("experiment.trails", r"\[experiment\] has no key 'trails'; did you mean 'experiment.trials'"),
    ("behaviors.fowrard.speed", "has behaviors.fowrard; did you mean 'behaviors.forward.speed'"),
    ("robots.walker.learners.pik.when", "no learner 'pik'; did you mean "
                                        "'robots.walker.learners.pick.when'"),
    ("sceen.goal", "'sceen' is not a section of the spec; did you mean 'scene.goal'"),
    ("scene.type", "cannot be set"),
])
def test_bad_paths_name_the_path_and_suggest(spec, pm, path, message):
    value = "toy_tally" if path.endswith("type") else 1
    with pytest.raises(UserError, match=message):
        apply_overrides(spec, {path: value}, pm)


def test_learner_shorthand_needs_exactly_one_learner(tmp_path, pm):
    path = toy.write_specs(tmp_path, extra='[robots.other]\nspec = "walker.toml"\ncount = 1\n')
    spec = ExperimentSpec.from_toml(path, pm)
    with pytest.raises(UserError, match="found 2; write one of: robots.walker.learners.pick.x, "
                                        "robots.other.learners.pick.x"):
        apply_overrides(spec, {"learner.x": 1}, pm)
    both = apply_overrides(spec, {"learners.pick.type": "toy_tally"}, pm)
    assert {g.spec.learners["pick"][0].type for g in both.robots.values()} == {"toy_tally"}


def test_valid_paths_lists_parameters_with_defaults(spec, pm):
    paths = valid_paths(spec, pm)
    for path in ("scene.goal", "robots.walker.behaviors.forward.jitter", "learner.type",
                 "arbiter.layers", "experiment.max_cycles", "record.snapshots"):
        assert path in paths


def test_bad_set_on_the_command_line_is_one_line_exit_2(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(commands, "PM_FACTORY",
                        PluginFile((str(TOY_FILE),), load_entrypoints=False))
    spec_file = toy.write_specs(tmp_path)
    for command in ("run", "sweep"):
        assert main([command, str(spec_file), "--set", "robots.walkr.count=1",
                     "--out", str(tmp_path / command)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1
        assert err.startswith("error: --set robots.walkr.count: no robot group 'walkr'")
        assert "did you mean 'robots.walker.count'?" in err
        assert not (tmp_path / command).exists()
    assert main(["sweep", str(spec_file), "--list-paths"]) == 0
    assert "robots.walker.learners.pick.type" in capsys.readouterr().out.split()


def test_nested_parameter_tables_are_entered(spec, pm):
    import attrs

    rs = spec.robots["walker"].spec
    nested = attrs.evolve(rs, arbiter=attrs.evolve(
        rs.arbiter, params={**rs.arbiter.params, "inhibit": {"back": ["dash"]}}))
    spec = attrs.evolve(spec, robots={"walker": attrs.evolve(spec.robots["walker"],
                                                             spec=nested)})
    new = apply_overrides(spec, {"arbiter.inhibit.back": ["wait"]}, pm)
    assert new.robots["walker"].spec.arbiter.params["inhibit"] == {"back": ["wait"]}
    assert spec.robots["walker"].spec.arbiter.params["inhibit"] == {"back": ["dash"]}
    with pytest.raises(UserError, match="arbiter.layers.x: layers is not a table in the robot"):
        apply_overrides(spec, {"arbiter.layers.x": 1}, pm)
