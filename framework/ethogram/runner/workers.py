"""Seeds side by side: ``ethogram run --jobs N``.

The seeds of a run are independent: each has its own robots (their generators come from the
seed and the robot's name, :mod:`ethogram.runner.seeding`) and every trial's scene is reset
with that trial's seed. So N worker processes can run them at once, while the parent does
everything that has an order — writes each trial into the run directory, calls the observer
hooks, moves the resume point, reports progress — in exactly the order of the serial run,
seed by seed and trial by trial. The run directory is the same file for file for any N (the
wall times of ``timing.jsonl`` aside); an interrupted run resumes from its last committed trial
with any N, and what a worker had run past it is run again, to the same result.

Workers are forked, each from the parent's state just before the first trial: the plugins,
the parsed spec and the compiled kernels come with it, nothing is pickled but the finished
trials (plain data, :class:`~ethogram.runner.experiment.Done`). Where processes cannot be
forked (not Linux) the seeds run one after the other. Rejected: the sweep's process pool,
whose jobs are whole run directories — a run's seeds share one directory and one order.

Workers end with the parent: they ignore Ctrl-C (the parent answers it and stops them) and
die when the parent dies (as the sweep's pool workers do).
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from queue import Empty
from collections.abc import Generator, Mapping
from typing import TYPE_CHECKING, Any

from ethogram.errors import UserError

if TYPE_CHECKING:
    from ethogram.runner.experiment import Done, Runner

__all__ = ["parallel_trials"]

#: what a worker sends after its seed's last trial
_END = "end"
#: seconds between two looks at whether the worker being waited for is still alive
WAIT = 1.0


def _worker(runner: Runner, si: int, first: int, saved: Mapping[str, Any], queue: Any,
            slots: Any, parent: int) -> None:
    from ethogram.runner.experiment import _Scene
    from ethogram.runner.sweep import _die_with

    _die_with(parent, child=True)
    scene = _Scene()
    with slots:  # at most N seeds at a time
        try:
            for item in runner.seed_trials(si, first, saved, scene):
                queue.put(item)
            queue.put(_END)
        except BaseException as exc:  # noqa: BLE001 - the parent raises it
            # UserError subclasses with several arguments do not unpickle: send the message
            queue.put(UserError(str(exc)) if isinstance(exc, UserError) else
                      RuntimeError(f"{type(exc).__name__}: {exc}"))
        finally:
            scene.close()


def parallel_trials(runner: Runner, point: Mapping[str, Any], jobs: int
                    ) -> Generator[tuple[int, int] | Done]:
    """The same items as :meth:`Runner.serial_trials`, in the same order, with the seeds run
    by up to ``jobs`` forked workers."""
    if sys.platform != "linux" or "fork" not in multiprocessing.get_all_start_methods():
        yield from runner.serial_trials(point)
        return
    context = multiprocessing.get_context("fork")
    slots = context.BoundedSemaphore(jobs)
    workers = []
    try:
        for si in range(point["seed_index"], len(runner.spec.seeds)):
            first = point["next_trial"] if si == point["seed_index"] else 0
            queue = context.Queue()
            process = context.Process(
                target=_worker, name=f"ethogram-seed-{runner.spec.seeds[si]}", daemon=True,
                args=(runner, si, first, point["robots"] if first else {}, queue, slots,
                      os.getpid()))
            process.start()
            workers.append((process, queue))
        for process, queue in workers:  # seed by seed, in the run's order
            while True:
                try:
                    item = queue.get(timeout=WAIT)
                except Empty:
                    if process.is_alive():
                        continue
                    raise UserError(f"the worker running {process.name} ended (exit code "
                                    f"{process.exitcode}) before its last trial; the trials "
                                    f"committed are kept: resume with --resume") from None
                if item == _END:
                    break
                if isinstance(item, BaseException):
                    raise item
                yield item
            process.join()
    finally:
        for process, _queue in workers:
            if process.is_alive():
                process.kill()
            process.join()
