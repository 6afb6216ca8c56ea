"""Plugin loading, registries, broken plugins, allow/block lists, strict mode."""

from __future__ import annotations

import importlib.metadata
import json
import types

import pytest

from ethogram import hookimpl
from ethogram.cli import main
from ethogram.errors import (
    BrokenPluginError,
    ComponentConflictError,
    DuplicateComponentError,
    UnknownComponentError,
    UserError,
)
from ethogram.plugins import ENTRY_POINT_GROUP, get_plugin_manager

from .conftest import Forward, Rest, Wiggle


def test_builtins_are_registered_like_plugins(ethogram_pm):
    infos = {i.name: i for i in ethogram_pm.plugin_infos()}
    assert infos["ethogram"].builtin
    assert infos["ethogram"].components == {
        "arbiter": ["hierarchy", "subsumption"], "learner": ["random_choice"]}
    assert ethogram_pm.arbiters.entry("subsumption").plugin == "ethogram"


def test_import_ethogram_loads_no_plugin():
    import subprocess
    import sys

    code = ("import sys, ethogram; "
            "print(any(m.startswith('ethogram_') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_inline_plugin_components_are_found(pm):
    assert pm.behaviors.get("forward") is Forward
    assert "forward" in pm.infos["test-behaviors"].components["behavior"]


def test_unknown_name_suggests_the_nearest(pm):
    with pytest.raises(UnknownComponentError) as err:
        pm.behaviors.get("forwrd")
    assert str(err.value) == (
        "unknown behavior 'forwrd'; did you mean 'forward'? "
        "installed behaviors: avoid, forward, rest, seek, wiggle")


def test_a_name_two_plugins_register_is_contested_not_won(pm):
    class Again:
        @staticmethod
        @hookimpl
        def ethogram_register_behaviors(registry):
            class Other(Forward):
                pass

            registry.add(Other)  # name "forward", like test-behaviors' Forward
            registry.add(Wiggle, name="wiggle2")

    pm.add_plugin(Again, "again", distribution="ethogram-again")
    with pytest.raises(ComponentConflictError) as err:
        pm.behaviors.get("forward")
    assert str(err.value) == (
        "behavior 'forward' is provided by 2 plugins: plugin 'test-behaviors' and plugin "
        "'again' (distribution ethogram-again); choose one by writing the qualified name "
        "'test-behaviors:forward' or 'ethogram-again:forward', or set "
        "ETHOGRAM_BLOCK_PLUGINS=test-behaviors or ETHOGRAM_BLOCK_PLUGINS=again (or list the "
        "plugins to load in ETHOGRAM_PLUGINS); 'ethogram plugins' lists the conflict")
    assert pm.behaviors.get("test-behaviors:forward") is Forward
    assert pm.behaviors.get("ethogram-again:forward") is not Forward
    assert pm.behaviors.get("again:forward") is pm.behaviors.get("ethogram-again:forward")
    # nothing else of either plugin is withdrawn, and neither is broken
    assert pm.behaviors.get("wiggle2") is Wiggle and pm.behaviors.get("rest") is Rest
    infos = {i.name: i for i in pm.plugin_infos()}
    assert infos["again"].status == infos["test-behaviors"].status == "ok"
    assert infos["again"].conflicts == infos["test-behaviors"].conflicts == {
        "behavior": ["forward"]}
    assert pm.conflicts() == [{"kind": "behavior", "name": "forward", "providers": [
        {"plugin": "test-behaviors", "distribution": None},
        {"plugin": "again", "distribution": "ethogram-again"}]}]
    with pytest.raises(UserError, match="'nobody' provides no behavior 'forward'; it is "
                                        "provided as test-behaviors:forward, "
                                        "ethogram-again:forward"):
        pm.behaviors.get("nobody:forward")
    pm.remove_plugin("again")
    assert pm.behaviors.get("forward") is Forward  # one provider left: no conflict


def test_one_plugin_registering_a_name_twice_is_broken(ethogram_pm):
    class Twice:
        @staticmethod
        @hookimpl
        def ethogram_register_behaviors(registry):
            registry.add(Forward)
            registry.add(Forward)

    ethogram_pm.add_plugin(Twice, "twice", distribution="ethogram-twice")
    info = {i.name: i for i in ethogram_pm.plugin_infos()}["twice"]
    assert info.status == "broken"
    assert info.error == (
        f"{DuplicateComponentError.__name__}: behavior 'forward' is registered twice: by plugin "
        "'twice' (ethogram-twice) and by plugin 'twice' (ethogram-twice); uninstall one of them "
        "or block one with ETHOGRAM_BLOCK_PLUGINS")


def test_a_plugin_calling_sys_exit_is_broken_like_one_that_raises(pm):
    class Quitter:
        @staticmethod
        @hookimpl
        def ethogram_register_behaviors(registry):
            raise SystemExit(3)

    pm.add_plugin(Quitter, "quitter")
    infos = {i.name: i for i in pm.plugin_infos()}
    assert infos["quitter"].status == "broken"
    assert infos["quitter"].error == "SystemExit: called sys.exit(3)"
    assert pm.behaviors.get("forward") is Forward


def test_registering_a_non_behavior_is_refused(ethogram_pm):
    class Bad:
        @staticmethod
        @hookimpl
        def ethogram_register_behaviors(registry):
            registry.add(object, name="thing")

    ethogram_pm.add_plugin(Bad, "bad")
    infos = {i.name: i for i in ethogram_pm.plugin_infos()}
    assert infos["bad"].status == "broken"
    assert "expected a subclass of ethogram.Behavior" in infos["bad"].error


def test_plugin_raising_in_a_hook_is_broken_and_withdrawn(pm):
    class Half:
        @staticmethod
        @hookimpl
        def ethogram_register_behaviors(registry):
            class Mine(Forward):
                name = "mine"

            registry.add(Mine)
            raise RuntimeError("disk on fire")

    pm.add_plugin(Half, "half")
    infos = {i.name: i for i in pm.plugin_infos()}
    assert infos["half"].status == "broken"
    assert "RuntimeError: disk on fire" in infos["half"].error
    assert infos["test-behaviors"].status == "ok"
    with pytest.raises(BrokenPluginError) as err:
        pm.behaviors.get("mine")
    assert "behavior 'mine' comes from plugin 'half', which failed to load" in str(err.value)


def test_bad_hook_name_is_a_broken_plugin(ethogram_pm):
    module = types.ModuleType("typo_plugin")

    @hookimpl
    def ethogram_register_behaviours(registry):  # British spelling: not a hook
        pass

    module.ethogram_register_behaviours = ethogram_register_behaviours
    ethogram_pm.add_plugin(module, "typo")
    info = ethogram_pm.infos["typo"]
    assert info.status == "broken"
    assert info.error == ("UserError: unknown hook 'ethogram_register_behaviours'; "
                          "did you mean 'ethogram_register_behaviors'?")


class _FakeDist:
    name = "ethogram-fake"
    version = "9.9"


def _fake_entry_points(monkeypatch, *eps):
    points = []
    for name, value in eps:
        ep = importlib.metadata.EntryPoint(name, value, ENTRY_POINT_GROUP)
        points.append(ep)
    real = importlib.metadata.entry_points

    def entry_points(**kw):
        if kw.get("group") == ENTRY_POINT_GROUP:
            return importlib.metadata.EntryPoints(points)
        return real(**kw)

    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)


def test_plugin_failing_at_import_is_listed_and_cli_still_works(monkeypatch, capsys):
    _fake_entry_points(monkeypatch, ("ghost", "ethogram_no_such_module_xyz._plugin"))
    pm = get_plugin_manager(environ={})
    info = pm.infos["ghost"]
    assert info.status == "broken"
    assert "ModuleNotFoundError" in info.error
    assert main(["plugins", "--json"]) == 0
    listed = {p["name"]: p for p in json.loads(capsys.readouterr().out)}
    assert listed["ghost"]["status"] == "broken"
    assert listed["ethogram"]["status"] == "ok"
    assert main(["plugins"]) == 0
    assert "broken: ModuleNotFoundError" in capsys.readouterr().out


def test_unknown_name_with_a_broken_plugin_mentions_it(monkeypatch):
    _fake_entry_points(monkeypatch, ("ghost", "ethogram_no_such_module_xyz._plugin"))
    pm = get_plugin_manager(environ={})
    with pytest.raises(UnknownComponentError) as err:
        pm.behaviors.get("searching_block")
    assert "broken plugins that may provide it: 'ghost' (ModuleNotFoundError" in str(err.value)


def test_strict_mode_makes_a_broken_plugin_fatal(monkeypatch):
    _fake_entry_points(monkeypatch, ("ghost", "ethogram_no_such_module_xyz._plugin"))
    with pytest.raises(UserError, match="plugin 'ghost' is broken.*strict mode"):
        get_plugin_manager(environ={"ETHOGRAM_STRICT_PLUGINS": "1"})


def test_allow_and_block_lists(monkeypatch):
    _fake_entry_points(monkeypatch, ("ghost", "nowhere_a._plugin"), ("other", "nowhere_b._plugin"))
    pm = get_plugin_manager(environ={"ETHOGRAM_PLUGINS": "other"})
    assert pm.infos["ghost"].status == "blocked"
    assert pm.infos["other"].status == "broken"
    pm = get_plugin_manager(environ={"ETHOGRAM_BLOCK_PLUGINS": "ghost, other"})
    assert {pm.infos["ghost"].status, pm.infos["other"].status} == {"blocked"}
    pm = get_plugin_manager(environ={"ETHOGRAM_DISABLE_PLUGIN_AUTOLOAD": "1"})
    assert set(pm.infos) == {"ethogram"}


def test_tracing_writes_hook_calls(capsys):
    pm = get_plugin_manager(load_entrypoints=False, environ={"ETHOGRAM_TRACE_PLUGINS": "1"})
    pm.hook.ethogram_run_start(run={"name": "x"})
    assert "ethogram_run_start" in capsys.readouterr().err


def test_remove_plugin_rebuilds_registries(pm):
    assert "forward" in pm.behaviors
    pm.remove_plugin("test-behaviors")
    assert "forward" not in pm.behaviors
