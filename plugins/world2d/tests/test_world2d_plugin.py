"""Registration, conformance, lazy imports, the benchmark smoke run."""

from __future__ import annotations

import subprocess
import sys
import types

import pytest

from ethogram.testing import check_registered, check_sensor
from ethogram_world2d import bench, sensors

SENSORS = ["blob_camera", "contact", "floor_darkness", "goal_bearing", "infrared",
           "odometry", "sonar"]


def test_every_sensor_is_registered(ethogram_installed_pm):
    assert ethogram_installed_pm.sensors.by_plugin("world2d") == SENSORS


@pytest.mark.parametrize("name", SENSORS)
def test_registered_sensors_conform(ethogram_installed_pm, name):
    check_registered(ethogram_installed_pm, "sensor", name)


def test_spaces_are_returned_as_the_same_object_and_hold_the_readings():
    for cls in (sensors.InfraredSensor, sensors.SonarSensor, sensors.BlobCamera):
        check_sensor(cls)
        s = cls()
        assert s.space is s.space


def test_importing_the_plugins_compiles_nothing():
    code = ("import sys, ethogram_world2d, ethogram_world2d._plugin;"
            "from ethogram import get_plugin_manager;"
            "pm = get_plugin_manager(); pm.sensors; pm.bodies; pm.arenas;"
            "print('numba' in sys.modules, 'ethogram_world2d._kernels' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.split() == ["False", "False"]


def test_bad_sensor_parameters_are_refused():
    with pytest.raises(ValueError, match="beam_rays"):
        sensors.SonarSensor(beam_rays=0)
    with pytest.raises(ValueError, match="d_min, d_max"):
        sensors.InfraredSensor(d_min=0.05, d_max=0.01)
    with pytest.raises(ValueError, match="miss: classes"):
        sensors.BlobCamera(classes=("block",), miss={"home": 0.1})


def test_bench_baseline_too_new_or_missing_is_a_clear_exit(monkeypatch, capsys):
    # mpe2 1.2 has simple_spread_v4 only; a module without v3 stands for it
    monkeypatch.setitem(sys.modules, "mpe2", types.ModuleType("mpe2"))
    with pytest.raises(SystemExit) as exit_:
        bench.mpe_simple_spread(N=3)
    assert exit_.value.code == 2
    assert "pip install 'mpe2<1.2'" in capsys.readouterr().err


def test_bench_smoke(capsys):
    code = bench.main(["--budget", "0.01", "--robots", "3", "--scale-max", "0"])
    lines = capsys.readouterr().out.strip().splitlines()
    assert code in (0, 1)
    assert len(lines) == 2
    assert lines[0].startswith("sensor sweep") and "same readings" in lines[0]
    assert "ratio" in lines[0] and "target >= 5x" in lines[0]
    assert lines[1].startswith("world step") and "target >= 20x" in lines[1]


def test_scaling_smoke(tmp_path, capsys):
    from ethogram_world2d import scaling

    scaling.run([1, 10, 100], pioneer_max=10, budget=0.01, png=tmp_path / "curve.png")
    out = capsys.readouterr().out.splitlines()
    assert out[1] == "| body | robots | steps/s | robot-steps/s | x real time |"
    assert [line.split(" | ")[:2] for line in out[3:8]] == [
        ["| R1", "1"], ["| R1", "10"], ["| R1", "100"], ["| Pioneer", "1"], ["| Pioneer", "10"]]
    assert out[-2].startswith("broad phase (100 R1s, one sensing call)") and "ratio" in out[-2]
    assert (tmp_path / "curve.png").stat().st_size > 1000


def test_production_modules_import_no_test_helper_and_the_world_no_sensor_module():
    import ast
    from pathlib import Path

    import ethogram_world2d

    package = Path(ethogram_world2d.__file__).parent
    for path in sorted(package.glob("*.py")):
        if path.name == "testing.py":
            continue
        imported = {node.module for node in ast.walk(ast.parse(path.read_text()))
                    if isinstance(node, ast.ImportFrom) and node.module}
        assert not {"ethogram.testing", "ethogram_world2d.testing"} & imported, path.name
        if path.name == "world.py":
            assert "ethogram_world2d.sensors" not in imported
