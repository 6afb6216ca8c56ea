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
    for name in [m for m in sys.modules if m.startswith("mpe2.")]:  # imported by another test
        monkeypatch.delitem(sys.modules, name)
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
    assert out[1] == ("| body | robots | steps/s | robot-steps/s | x real time | "
                      "CPU: robot-steps/s | CPU: x real time |")
    assert [line.split(" | ")[:2] for line in out[3:8]] == [
        ["| R1", "1"], ["| R1", "10"], ["| R1", "100"], ["| Pioneer", "1"], ["| Pioneer", "10"]]
    assert out[-2].startswith("broad phase (100 R1s, one sensing call)") and "ratio" in out[-2]
    assert (tmp_path / "curve.png").stat().st_size > 1000


def test_scaling_report_says_which_targets_are_met(capsys):
    from ethogram_world2d import scaling

    def row(n, per_robot, cpu_per_robot):
        return {"robots": float(n), "steps_per_s": per_robot / n, "robot_steps_per_s": per_robot,
                "real_time": per_robot / n / 10, "cpu_robot_steps_per_s": cpu_per_robot,
                "cpu_real_time": cpu_per_robot / n / 10}

    rows = {"R1": [row(100, 100_000, 150_000), row(10_000, 150_000, 250_000)], "Pioneer": []}
    assert not scaling.report(rows, 1e-3, 1e-1, profile=(1e-3, 3e-3))  # 1.5x < 2x (wall)
    out = capsys.readouterr().out
    assert ("1.50x real time by the wall clock, 2.50x by CPU time; target >= 2x; NOT MET "
            "(wall), met (CPU)") in out
    assert "ratio 1.50 (CPU time: 1.67); target >= 0.5 (within 2x); met" in out
    assert "baseline reference profile (drive joints, tree) 3.00 ms; ratio 3.0x" in out
    rows["R1"][1] = row(10_000, 40_000, 40_000)
    assert not scaling.report(rows, 1e-3, 1e-1)
    assert "ratio 0.40 (CPU time: 0.27); target >= 0.5 (within 2x); NOT MET" in capsys.readouterr().out
    rows["R1"][1] = row(10_000, 250_000, 250_000)
    assert scaling.report(rows, 1e-3, 1e-1)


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
