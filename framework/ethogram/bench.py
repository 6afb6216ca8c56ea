"""``make bench``: every benchmark of every installed plugin, then the kernel's own.

Each plugin that has benchmarks provides a module ``ethogram_<name>.bench`` with
``main(argv) -> int``; it prints one line per benchmark with the figure, the baseline measured
in the same run, the ratio and the target. The kernel's own benchmark times a control cycle of
a subsumption controller against a hand-written ``if``/``elif`` priority controller over the
same behaviors — the cost of the generality.

Run one plugin's benchmarks with ``python -m ethogram_<name>.bench``; this module with
``python -m ethogram.bench [--only NAME ...]``.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.metadata
import sys
import time
from collections.abc import Sequence
from typing import ClassVar

import attrs

from ethogram.behavior import Behavior
from ethogram.controller import Controller
from ethogram.plugins import ENTRY_POINT_GROUP
from ethogram.subsumption import Subsumption
from ethogram.types import BehaviorKind, Command

#: the generic controller may cost at most this many times the hand-written one
CONTROLLER_OVERHEAD_TARGET = 4.0


@attrs.define
class _Threshold(Behavior):
    name: ClassVar[str] = "bench_threshold"
    symbol: ClassVar[str] = "A"
    kind: ClassVar[BehaviorKind] = BehaviorKind.MAINTENANCE
    key: str = "near"
    command_: Command = Command(-0.1, 0.1)

    def applicable(self, observation):
        return observation[self.key] < 0.3

    def command(self, observation):
        return self.command_


@attrs.define
class _Always(Behavior):
    name: ClassVar[str] = "bench_always"
    symbol: ClassVar[str] = "S"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK
    command_: Command = Command(0.2, 0.2)

    def command(self, observation):
        return self.command_


def bench_controller(cycles: int = 200_000, rounds: int = 5) -> tuple[float, float]:
    """Microseconds per cycle: (generic controller, hand-written controller).

    The two are timed in alternating rounds of ``cycles // rounds`` cycles and each keeps its
    fastest round (as ``timeit`` does): a sub-microsecond cycle timed once on a shared machine
    measures the neighbours and the clock speed as much as the code.
    """
    behaviors = {f"t{i}": _Threshold(key=f"k{i}") for i in range(7)}
    behaviors["cruise"] = _Always()
    controller = Controller(behaviors, Subsumption(layers=list(behaviors)))
    controller.reset(0)
    observations = [{f"k{i}": (0.1 if (c + i) % 11 == 0 else 1.0) for i in range(7)}
                    for c in range(64)]
    listed = list(behaviors.values())

    def by_hand(obs):
        for b in listed:
            if b.applicable(obs):
                return b.command(obs)
        return None

    def timed(cycle, n: int) -> float:
        start = time.perf_counter()
        for c in range(n):
            cycle(observations[c & 63])
        return (time.perf_counter() - start) / n * 1e6

    n = max(cycles // rounds, 1)
    generic = hand = float("inf")
    for _ in range(rounds):
        generic = min(generic, timed(controller.act, n))
        hand = min(hand, timed(by_hand, n))
    return generic, hand


def _plugin_bench_modules() -> list[str]:
    found = []
    for ep in sorted(importlib.metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        package = ep.value.split(":")[0].rsplit(".", 1)[0]
        try:
            importlib.util.find_spec(f"{package}.bench")  # type: ignore[attr-defined]
        except ModuleNotFoundError:
            continue
        if importlib.util.find_spec(f"{package}.bench") is not None:  # type: ignore[attr-defined]
            found.append(package)
    return found


def main(argv: Sequence[str] | None = None) -> int:
    import importlib.util  # noqa: F401 - used through importlib.util above

    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="python -m ethogram.bench", description=__doc__.split("\n")[0])
    parser.add_argument("--only", nargs="*", default=None, help="plugin packages to run")
    parser.add_argument("--quick", action="store_true", help="smaller sizes (smoke run)")
    args = parser.parse_args(argv)
    status = 0
    cycles = 20_000 if args.quick else 200_000
    if args.only is None or "ethogram" in args.only:
        generic, hand = bench_controller(cycles)
        ratio = generic / hand
        verdict = "PASS" if ratio <= CONTROLLER_OVERHEAD_TARGET else "FAIL"
        print(f"kernel controller cycle (8 behaviors, subsumption): {generic:.2f} us, "
              f"hand-written baseline {hand:.2f} us, ratio {ratio:.2f}x "
              f"(target <= {CONTROLLER_OVERHEAD_TARGET}x) {verdict}", flush=True)
        status |= verdict == "FAIL"
    for package in _plugin_bench_modules():
        if args.only is not None and package not in args.only:
            continue
        print(f"== {package}", flush=True)
        module = importlib.import_module(f"{package}.bench")
        extra = ["--quick"] if args.quick else []
        try:
            status |= int(module.main(extra) or 0)
        except SystemExit as exc:  # argparse in a plugin's bench
            status |= int(exc.code or 0)
    return status


if __name__ == "__main__":
    sys.exit(main())
