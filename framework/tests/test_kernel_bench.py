"""Smoke run of the kernel benchmark's code path (no timing is asserted)."""

from ethogram.bench import bench_controller, main


def test_controller_bench_runs_and_reports(capsys):
    generic, hand = bench_controller(cycles=500)
    assert generic > 0 and hand > 0
    assert main(["--only", "ethogram", "--quick"]) in (0, 1)
    line = capsys.readouterr().out
    assert line.startswith("kernel controller cycle (8 behaviors, subsumption): ")
    assert "hand-written baseline" in line and "ratio" in line
