"""The experiment machinery: run, sweep, plot, replay, compare.

Everything a study needs beyond composing robots: :func:`run_experiment` runs a spec's trials
and seeds into a resumable run directory (:mod:`ethogram.runner.rundir`), schedules change
conditions mid-run (:mod:`ethogram.runner.schedule`), :mod:`~ethogram.runner.overrides`
addresses spec keys for sweeps, :mod:`~ethogram.runner.sweep` runs grids on a process pool or
Ray, and :mod:`~ethogram.runner.plot`, :mod:`~ethogram.runner.replay` and
:mod:`~ethogram.runner.compare` look at the results. The ``ethogram`` subcommands are in
:mod:`ethogram.runner.commands`. Heavy optional libraries (matplotlib, imageio, tqdm, ray) are
imported only by the functions that need them.
"""

from __future__ import annotations

from ethogram.runner.experiment import RunResult, Runner, run_experiment
from ethogram.runner.seeding import robot_generator, trial_seed

__all__ = ["RunResult", "Runner", "run_experiment", "robot_generator", "trial_seed"]
