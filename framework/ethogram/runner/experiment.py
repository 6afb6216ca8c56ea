"""Running an experiment: trials of a scene driven by controllers, written to a run directory.

The loop joins a scene and controllers only through the conventions of :mod:`ethogram.scene`:
a PettingZoo ``ParallelEnv`` (recognised by ``possible_agents``) gets a dict of commands, one
per live agent; a Gymnasium ``Env`` is driven by the run's single robot, agent
``<group>_0``. Each cycle every live robot's controller acts on its observation, the scene
steps, and each controller gets its reward as :meth:`Controller.feedback` (``failure=True``
when the scene reports a ``"failure"`` event). One trial is one episode, cut at
``experiment.max_cycles`` if the scene has not ended it.

Per trial the runner writes one metrics line (``seed``, ``trial``, ``trial_seed``, ``cycles``,
``sim_time`` = cycles x control period, ``robots``, ``reward`` and ``reward.<group>`` summed
over the group's robots, ``events.<name>`` counted over all robots), the trial's event log
(``cycle`` is the index of the control cycle a choice or event happened in; a snapshot's
``cycle`` is the number of cycles done),
its wall-clock time, then checkpoints (see :mod:`ethogram.runner.rundir` for why this order
makes SIGKILL harmless). Each controller's ``end_trial`` gets its own outcome: ``cycles``,
``reward``, ``terminated``, ``truncated`` (0/1) and its ``events.<name>`` counts.
"""

from __future__ import annotations

import json
import shutil
import time
from collections.abc import Callable, Generator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import attrs

from ethogram.controller import Controller
from ethogram.errors import SpecError, UserError
from ethogram.params import parameters
from ethogram.runner import arrays as swarm_path
from ethogram.runner import rundir
from ethogram.runner.logs import parse_log
from ethogram.runner.lock import LOCK_FILE, DirectoryLock
from ethogram.runner.metadata import build_metadata
from ethogram.runner.schedule import (
    Conditions,
    Record,
    Schedule,
    check_scene,
    parse_record,
    parse_schedule,
)
from ethogram.runner.seeding import generator_state, restore_generator, robot_generator, trial_seed
from ethogram.runner.tracelog import TraceLog
from ethogram.scene import using_plugins
from ethogram.spec import ExperimentSpec, RobotSpec, check_seeds

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["RunResult", "Runner", "Done", "run_experiment", "make_scene", "is_parallel"]


@attrs.define
class RunResult:
    """What a finished (or interrupted) run did."""

    run_dir: Path
    seeds: list[int]
    trials: int
    #: trials completed over all seeds, including those of an earlier, interrupted session
    completed: int
    #: ``"completed"`` or ``"interrupted"``
    status: str
    wall_time: float = 0.0
    sim_time: float = 0.0


def is_parallel(env: Any) -> bool:
    """Whether ``env`` is a PettingZoo ParallelEnv (rather than a Gymnasium Env)."""
    return hasattr(env, "possible_agents")


def scene_kwargs(spec: ExperimentSpec, factory: Any, conditions: Conditions) -> dict[str, Any]:
    """The keyword arguments the scene factory is called with for ``conditions``."""
    declared = parameters(factory)
    kwargs = dict(conditions.scene)
    if "robots" in declared or "**" in declared:
        kwargs["robots"] = conditions.robots_arg()
    if spec.max_cycles is not None and "max_cycles" in declared and "max_cycles" not in kwargs:
        kwargs["max_cycles"] = spec.max_cycles
    return kwargs


def make_scene(scene_type: str, factory: Callable[..., Any], kwargs: Mapping[str, Any],
               file: object = None, key: str = "scene", render_mode: str | None = None,
               pm: PluginManager | None = None) -> Any:
    """Call the scene factory (building its bodies and behaviors from ``pm``'s registries,
    see :func:`ethogram.scene.using_plugins`); its complaints become a SpecError at ``key``."""
    call = dict(kwargs)
    if render_mode is not None:
        call["render_mode"] = render_mode
    try:
        if pm is None:
            return factory(**call)
        with using_plugins(pm):
            return factory(**call)
    except SpecError as exc:
        if exc.file is not None:
            raise
        raise SpecError(file, f"{key}.{exc.key}" if exc.key else key, exc.problem,
                        exc.fix) from None
    except UserError as exc:
        raise SpecError(file, key, f"scene {scene_type!r}: {exc}") from None
    except (TypeError, ValueError, KeyError) as exc:
        raise SpecError(file, key, f"scene {scene_type!r} rejected its parameters: {exc}",
                        "see the scene's documentation for valid values") from None


def reset_scene(env: Any, seed: int, spec: ExperimentSpec) -> tuple[Any, Any]:
    """``env.reset(seed=seed)``; a scene refusing its layout there is a SpecError at ``scene``."""
    try:
        return env.reset(seed=seed)
    except (TypeError, ValueError, KeyError) as exc:
        raise SpecError(spec.file, "scene", f"scene {spec.scene.type!r} could not start a "
                        f"trial: {exc}", "see the scene's documentation for valid values"
                        ) from None


@attrs.define(eq=False)
class _Robot:
    agent: str
    group: str
    spec: RobotSpec
    #: the trial whose conditions gave ``spec`` (to rebuild it on resume)
    built_at: int
    controller: Controller
    generator: Any


@attrs.define
class Done:
    """One finished trial as plain data: everything :meth:`Runner._commit` writes of it (so a
    worker process can run the trial and the parent commit it)."""

    seed: int
    seed_index: int
    trial: int
    metrics: dict[str, Any]
    log: list[dict]
    snapshots: list[str] | None
    wall: float
    #: the learners' records, ``(agent, learner, record)`` (rows of ``learners.jsonl``)
    records: list[tuple[str, str, Any]]
    #: every robot's learned state, by agent
    states: dict[str, Any]
    #: what resuming needs besides the states, by agent: group, built_at, generator state
    robots: dict[str, dict[str, Any]]


@attrs.define
class _Scene:
    """The scene a sequence of trials runs in, rebuilt when the conditions change it."""

    env: Any = None
    kwargs: dict[str, Any] | None = None

    def close(self) -> None:
        if self.env is not None:
            self.env.close()
            self.env = None


class Runner:
    """Runs an experiment spec into a run directory; resumable.

    Args:
        spec: the parsed experiment spec (with any ``--set`` overrides applied).
        pm: the plugin manager the components come from.
        run_dir: the output directory.
        seeds: override the spec's seeds.
        trials: override the spec's number of trials.
        overrides: the ``--set`` overrides applied to ``spec`` (recorded in the metadata).
        progress: called after every trial with ``(done, total, sim_seconds, wall_seconds)``.
        log: logger names to use besides those of the spec's ``[log] to`` (``--log``).
        jobs: seeds run side by side in this many worker processes (``--jobs``; see
            :mod:`ethogram.runner.workers`); the run directory is the same for any number.
    """

    def __init__(self, spec: ExperimentSpec, pm: PluginManager, run_dir: str | Path, *,
                 seeds: Sequence[int] | None = None, trials: int | None = None,
                 overrides: Mapping[str, Any] | None = None,
                 progress: Callable[[int, int, float, float], None] | None = None,
                 log: Sequence[str] = (), jobs: int = 1) -> None:
        if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
            raise UserError(f"--jobs: expected a positive integer, got {jobs!r}")
        self.jobs = jobs
        if trials is not None:
            if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
                raise UserError(f"--trials: expected a positive integer, got {trials!r}")
            spec = attrs.evolve(spec, trials=trials)
        if seeds is not None:
            if not seeds:
                raise UserError("--seeds: no seeds given; write e.g. --seeds 0:10")
            try:
                check_seeds(list(seeds))
            except SpecError as exc:
                raise UserError(f"--seeds: {exc.problem}; {exc.fix}") from None
            spec = attrs.evolve(spec, seeds=tuple(seeds))
        for seed in spec.seeds:
            trial_seed(seed, 0)  # rejects negative seeds with a clear error
        if not spec.robots:
            raise SpecError(spec.file, "robots", "no robots",
                            "add a [robots.<group>] table with spec and count")
        self.spec = spec
        self.pm = pm
        self.run_dir = Path(run_dir)
        check_scene(spec, pm)
        self.schedule: Schedule = parse_schedule(spec, pm)
        self.record: Record = parse_record(spec)
        for group in spec.robots.values():
            group.spec.validate(pm)  # the controller and the body
        self.factory = spec.scene.resolve(pm, "scene")
        self.progress = progress
        #: trials committed by this call of :meth:`run`
        self._committed = 0
        self._created = False
        self._wrote = False
        self._lock = DirectoryLock(self.run_dir)
        self.metadata = build_metadata(spec, pm, self.schedule, self.record, list(spec.seeds),
                                       spec.trials, overrides or {})
        # which loggers see the run (see ethogram.runner.logs); not a condition of the results,
        # so a resumed run may log elsewhere
        self.metadata["log"] = parse_log(spec.log, pm, extra=log, file=spec.file)

    # --- before the first trial ---------------------------------------------------------------

    def preflight(self) -> None:
        """Every check the run makes before its first trial, without stepping anything.

        Each distinct scene of the schedule is built (its factory's own checks), and each
        robot is checked against it: the agents it names, a single-robot scene's one robot,
        recording support, the roles the scene knows, and every observation key the robot's
        behaviors, arbiter and learners read. ``ethogram validate`` runs exactly this, so what
        it calls ok, ``run`` accepts.
        """
        done: list[dict[str, Any]] = []
        for trial in sorted({0} | {c.trial for c in self.schedule.changes}):
            conditions = self.schedule.at(trial)
            kwargs = scene_kwargs(self.spec, self.factory, conditions)
            if kwargs in done:
                continue
            done.append(kwargs)
            env = make_scene(self.spec.scene.type, self.factory, kwargs, self.spec.file,
                             pm=self.pm)
            try:
                self._check_fits(env, conditions, trial)
                # placing robots and blocks happens at reset: robots that do not fit the arena
                # are found here, before anything is written (nothing is stepped)
                reset_scene(env, trial_seed(self.spec.seeds[0], trial), self.spec)
            finally:
                env.close()

    def _check_fits(self, env: Any, conditions: Conditions, trial: int) -> None:
        scene = self.spec.scene.type
        agents = conditions.agents()
        parallel = is_parallel(env)
        if parallel:
            unknown = [a for a in env.possible_agents if a not in agents]
            if unknown:
                raise UserError(f"scene {scene!r} made agents {unknown} that the experiment "
                                f"has no robots for (robots: {sorted(agents)}); the scene must "
                                f"name agents <group>_<i>")
        elif len(agents) != 1:
            raise SpecError(self.spec.file, "robots",
                            f"scene {scene!r} is a single-robot Gymnasium env, but trial "
                            f"{trial} has {len(agents)} robots", "give exactly one robot "
                            "(count = 1)")
        if self.record.snapshots != frozenset() and not (
                hasattr(env, "snapshot") and hasattr(env, "render_snapshot")):
            raise SpecError(self.spec.file, "record.snapshots",
                            f"scene {scene!r} cannot record trials (it has no snapshot() and "
                            f"render_snapshot())", 'set snapshots = "none" for this scene')
        known_roles = tuple(getattr(env, "known_roles", ()))
        for group, (spec, count) in conditions.groups.items():
            if not count:
                continue
            for role in spec.roles or ():
                if role not in known_roles:
                    raise SpecError(spec.file, "robot.roles",
                                    f"scene {scene!r} knows no role {role!r}",
                                    f"roles it knows: {', '.join(known_roles) or 'none'}")
            agent = f"{group}_0"
            space = env.observation_space(agent) if parallel else env.observation_space
            keys = set(getattr(space, "spaces", {}) or {})
            missing = spec.build(self.pm, name=agent).missing_observations(keys)
            if missing:
                where, key = missing[0]
                raise SpecError(spec.file, where,
                                f"reads observation {key!r}, which scene {scene!r} does not "
                                f"give {agent} (it gives: {', '.join(sorted(keys)) or 'none'})",
                                f"use a body with that sensor, attach one with "
                                f"[sensors.{key.split('[', 1)[0]}], or a robot spec meant for "
                                f"this scene")

    @property
    def total(self) -> int:
        return len(self.spec.seeds) * self.spec.trials

    def notes(self) -> list[str]:
        """What the spec asks for that this run will not do, because ``trials`` cut it short:
        recordings of later trials, schedule changes at later trials."""
        trials = self.spec.trials
        notes = [n for n in (self.record.note(trials),) if n]
        late = sorted(c.trial for c in self.schedule.changes if c.trial >= trials)
        if late:
            notes.append(f"[[schedule]] changes at trials {late} come after this run's "
                         f"{trials} trial{'s' if trials != 1 else ''}; they do not happen")
        return notes

    # --- the run directory --------------------------------------------------------------------

    def _prepare(self, resume: bool) -> dict[str, Any]:
        """Lock and create (or check and rewind, when resuming) the run directory.

        Returns the resume point. Everything that can refuse the directory is checked before
        anything is written into it; the lock is held until :meth:`run` returns.
        """
        d = self.run_dir
        meta_text = rundir.dumps(self.metadata, indent=2) + "\n"
        if d.exists() and not d.is_dir():
            raise UserError(f"--out {d}: is a file, not a directory; choose another --out")
        if resume and not (d / rundir.METADATA).is_file():
            raise UserError(f"--resume: {d} is not a run directory (no {rundir.METADATA}); "
                            f"give the --out of the interrupted run")
        if not resume:
            _refuse_non_empty(d)
        self._created = not d.exists()
        self._lock = DirectoryLock(d).acquire()
        if resume:
            stored = rundir.read_json(d / rundir.METADATA)
            mine = json.loads(meta_text)
            for key in sorted(set(stored) | set(mine)):
                if key not in ("spec_file", "log") and stored.get(key) != mine.get(key):
                    raise UserError(f"--resume: {d} was made with a different {key!r} than "
                                    f"this command gives; resume with the same spec, --seeds, "
                                    f"--trials and --set, or start a new run with another --out")
            point = {"seed_index": 0, "next_trial": 0, "lengths": {}, "robots": {}}
            if (d / rundir.RESUME).is_file():
                point = rundir.read_resume_point(d, len(self.spec.seeds), self.spec.trials)
            rundir.truncate_to(d, point["lengths"])
            return point
        _refuse_non_empty(d)  # again, now that no other writer can be filling it
        self._wrote = True  # from here on, a failure before the first trial undoes this
        rundir.write_atomic(d / rundir.METADATA, meta_text)
        for name in rundir.APPEND_FILES:
            (d / name).touch()
        return {"seed_index": 0, "next_trial": 0, "lengths": rundir.file_lengths(d), "robots": {}}

    # --- controllers --------------------------------------------------------------------------

    def _build_robot(self, seed: int, agent: str, group: str, spec: RobotSpec,
                     built_at: int) -> _Robot:
        controller = spec.build(self.pm, name=agent)
        generator = robot_generator(seed, agent)
        controller.reset(generator)
        return _Robot(agent, group, spec, built_at, controller, generator)

    def _robots_for(self, seed: int, trial: int, conditions: Conditions,
                    robots: dict[str, _Robot]) -> list[_Robot]:
        """The robots of ``trial``, built when new (or when their group changed spec)."""
        out = []
        for group, (spec, count) in conditions.groups.items():
            for i in range(count):
                agent = f"{group}_{i}"
                robot = robots.get(agent)
                if robot is None or robot.spec != spec:
                    robot = robots[agent] = self._build_robot(seed, agent, group, spec, trial)
                out.append(robot)
        return out

    def _restore(self, seed: int, saved: Mapping[str, Any]) -> dict[str, _Robot]:
        robots = {}
        for agent, data in saved.items():
            try:
                built_at = int(data["built_at"])
                spec = self.schedule.at(built_at).groups[data["group"]][0]
                robot = self._build_robot(seed, agent, data["group"], spec, built_at)
                robot.controller.load_state_dict(rundir.from_plain(data["state"]))
                restore_generator(robot.generator, data["rng"])
            except (KeyError, ValueError, TypeError, IndexError, AttributeError) as exc:
                raise UserError(f"--resume: cannot restore {agent} from "
                                f"{self.run_dir / rundir.RESUME}: {type(exc).__name__}: {exc}; "
                                f"the run directory is damaged, start a new run") from None
            robots[agent] = robot
        return robots

    # --- running ------------------------------------------------------------------------------

    def run(self, *, resume: bool = False) -> RunResult:
        """Run every remaining trial of every seed; returns when done or interrupted.

        The run directory is locked for the whole call. If the call fails before the first
        trial is committed to a new directory, what it wrote is removed, so that the fixed
        command can be run again with the same ``--out``.
        """
        self._committed = 0
        self._wrote = False
        self.preflight()
        try:
            point = self._prepare(resume)
            return self._run(point, resume)
        except BaseException:
            if self._wrote and self._committed == 0:
                self._remove_half_made()
            raise
        finally:
            self._lock.release()

    def _remove_half_made(self) -> None:
        d = self.run_dir
        for name in (rundir.METADATA, rundir.RESUME, *rundir.APPEND_FILES):
            (d / name).unlink(missing_ok=True)
        for sub in ("checkpoints", "snapshots"):
            shutil.rmtree(d / sub, ignore_errors=True)
        if self._created:
            (d / LOCK_FILE).unlink(missing_ok=True)
            try:
                d.rmdir()
            except OSError:
                pass

    def _observe(self, name: str, **kwargs: Any) -> None:
        """Call observer hook ``name``; a plugin raising in it is one line naming both."""
        caller = getattr(self.pm.hook, name)
        try:
            caller(**kwargs)
        except (Exception, SystemExit) as exc:
            plugin = _culprit(caller, exc)
            kept = (f"the {self._committed} trials finished in this session are kept; resume "
                    f"with --resume" if self._committed else "no trial was finished")
            raise UserError(f"plugin {plugin!r} raised in hook {name}: "
                            f"{type(exc).__name__}: {exc}; {kept} once the plugin is fixed "
                            f"(or blocked with ETHOGRAM_BLOCK_PLUGINS={plugin})") from None

    def _run(self, point: dict[str, Any], resume: bool) -> RunResult:
        d = self.run_dir
        run_info = {**self.metadata, "run_dir": str(d), "resumed": resume}
        self._observe("ethogram_run_start", run=run_info)
        seeds = list(self.spec.seeds)
        trials = self.spec.trials
        done = point["seed_index"] * trials + point["next_trial"]
        status = "interrupted"
        started = time.perf_counter()
        sim_total = 0.0
        if self.jobs > 1 and len(seeds) - point["seed_index"] > 1:
            from ethogram.runner.workers import parallel_trials

            items = parallel_trials(self, point, self.jobs)
        else:
            items = self.serial_trials(point)
        try:
            for item in items:
                if isinstance(item, tuple):  # (seed, trial): the next trial to commit starts
                    self._observe("ethogram_trial_start", run=run_info, trial=item[1],
                                  seed=trial_seed(*item))
                    continue
                self._commit(item)
                self._committed += 1
                self._observe("ethogram_trial_end", run=run_info, trial=item.trial,
                              metrics=item.metrics)
                done += 1
                sim_total += item.metrics["sim_time"]
                if self.progress is not None:
                    self.progress(done, self.total, sim_total, time.perf_counter() - started)
            status = "completed"
        finally:
            items.close()  # the scene closed, any worker stopped
            result = RunResult(d, seeds, trials, done, status,
                               time.perf_counter() - started, sim_total)
            summary = attrs.asdict(result, recurse=False) | {"run_dir": str(d)}
            if status == "completed":
                self._observe("ethogram_run_end", run=run_info, summary=summary)
            else:  # an error is already on its way: a second one from a hook must not hide it
                try:
                    self.pm.hook.ethogram_run_end(run=run_info, summary=summary)
                except (Exception, SystemExit):
                    pass
        return result

    def serial_trials(self, point: Mapping[str, Any]) -> Generator[tuple[int, int] | Done]:
        """Every remaining trial of the run, in this process: ``(seed, trial)`` as it starts,
        then its :class:`Done`; the scene is kept while the conditions stay (each trial
        resets it with its seed)."""
        scene = _Scene()
        try:
            for si in range(point["seed_index"], len(self.spec.seeds)):
                first = point["next_trial"] if si == point["seed_index"] else 0
                yield from self.seed_trials(si, first, point["robots"] if first else {}, scene)
        finally:
            scene.close()

    def seed_trials(self, si: int, first: int, saved: Mapping[str, Any], scene: _Scene
                    ) -> Generator[tuple[int, int] | Done]:
        """The trials ``first, first + 1, ...`` of the run's seed number ``si``, from the
        robots ``saved`` in the resume point (none when ``first`` is 0), in ``scene``."""
        seed = self.spec.seeds[si]
        robots = self._restore(seed, saved) if first > 0 else {}
        for trial in range(first, self.spec.trials):
            conditions = self.schedule.at(trial)
            kwargs = scene_kwargs(self.spec, self.factory, conditions)
            if kwargs != scene.kwargs:
                scene.close()
                scene.env = make_scene(self.spec.scene.type, self.factory, kwargs,
                                       self.spec.file, pm=self.pm)
                scene.kwargs = kwargs
            active = self._robots_for(seed, trial, conditions, robots)
            yield seed, trial
            t0 = time.perf_counter()
            metrics, log, snapshots = self._trial(scene.env, scene.kwargs, seed, trial, active)
            for change in self.schedule.changes_at(trial):
                log.insert(0, {"seed": seed, "trial": trial, "schedule": change.describe()})
            wall = time.perf_counter() - t0
            records = [(a, name, record) for a, r in robots.items()
                       for name, learner in r.controller.learners().items()
                       for record in learner.records()]
            yield Done(seed, si, trial, metrics, log, snapshots, wall, records,
                       {a: r.controller.state_dict() for a, r in robots.items()},
                       {a: {"group": r.group, "built_at": r.built_at,
                            "rng": generator_state(r.generator)} for a, r in robots.items()})

    def _trial(self, env: Any, env_kwargs: Mapping[str, Any], seed: int, trial: int,
               active: list[_Robot]) -> tuple[dict[str, Any], list[dict], list[str] | None]:
        ts = trial_seed(seed, trial)
        by_agent = {r.agent: r for r in active}
        for robot in active:
            robot.controller.begin_trial(trial)
        record = self.record.records(trial)
        every = self.record.snapshot_every
        log_events = self.record.events
        snapshots: list[str] | None = None
        tracer: TraceLog | None = None
        if record:
            if not (hasattr(env, "snapshot") and hasattr(env, "render_snapshot")):
                raise SpecError(self.spec.file, "record.snapshots",
                                f"scene {self.spec.scene.type!r} cannot record trials (it has no "
                                f"snapshot() and render_snapshot())",
                                'set snapshots = "none" for this scene')
            header = {"scene": self.spec.scene.type, "kwargs": env_kwargs, "seed": seed,
                      "trial": trial, "trial_seed": ts, "agents": list(by_agent)}
            snapshots = [rundir.dumps(header)]
            tracer = TraceLog()
        rewards = dict.fromkeys(by_agent, 0.0)
        events: dict[str, dict[str, int]] = {a: {} for a in by_agent}
        ended = {a: (0, 0) for a in by_agent}
        log: list[dict[str, Any]] = []
        parallel = is_parallel(env)
        if parallel:
            obs, _infos = reset_scene(env, ts, self.spec)
            unknown = [a for a in env.agents if a not in by_agent]
            if unknown:
                raise UserError(f"scene {self.spec.scene.type!r} made agents {unknown} that the "
                                f"experiment has no robots for (robots: {sorted(by_agent)}); "
                                f"the scene must name agents <group>_<i>")
        else:
            if len(active) != 1:
                raise SpecError(self.spec.file, "robots",
                                f"scene {self.spec.scene.type!r} is a single-robot Gymnasium env, "
                                f"but trial {trial} has {len(active)} robots",
                                "give exactly one robot (count = 1)")
            single = active[0].agent
            ob, _info = reset_scene(env, ts, self.spec)
            obs = {single: ob}
        if snapshots is not None:
            snapshots.append(rundir.dumps({"cycle": 0, "snapshot": env.snapshot(), "labels": {},
                                           "trace": {}}))
        limit = self.spec.max_cycles
        cycle = 0
        live = list(env.agents) if parallel else [single]
        controllers = {a: r.controller for a, r in by_agent.items()}
        batch = swarm_path.batch_for(env, controllers) if parallel and tracer is None else None
        if batch is not None:  # a swarm: arrays both ways, the controllers as one batch
            cycle = swarm_path.run_cycles(env, batch, limit, rewards, events, ended,
                                          log if log_events else None, seed, trial)
            live = []  # every controller was told conclude()
        while live and (limit is None or cycle < limit):
            actions = {}
            for agent in live:
                controller = controllers[agent]
                actions[agent] = controller.act(obs[agent])
                if tracer is not None:
                    tracer.add(agent, controller.trace)
                if log_events and controller.trace.choices:
                    for choice in controller.trace.choices:
                        log.append({"seed": seed, "trial": trial, "cycle": cycle, "agent": agent,
                                    "learner": choice.learner, "option": choice.option,
                                    "criterion": choice.criterion})
            if parallel:
                obs, rew, term, trunc, infos = env.step(actions)
            else:
                ob, r, te, tr, info = env.step(actions[single])
                obs, rew, term, trunc, infos = ({single: ob}, {single: r}, {single: te},
                                                {single: tr}, {single: info})
            for agent in live:
                reward = float(rew.get(agent, 0.0))
                rewards[agent] += reward
                info = infos.get(agent)
                happened = info.get("events", ()) if info else ()
                counts = events[agent]
                for name in happened:
                    counts[name] = counts.get(name, 0) + 1
                    if log_events:
                        log.append({"seed": seed, "trial": trial, "cycle": cycle, "agent": agent,
                                    "event": name})
                controllers[agent].feedback(reward, failure="failure" in happened)
                if term.get(agent) or trunc.get(agent):
                    ended[agent] = (int(bool(term.get(agent))), int(bool(trunc.get(agent))))
                    if agent in obs:
                        controllers[agent].conclude(obs[agent])
            cycle += 1
            if snapshots is not None and cycle % every == 0:
                snapshots.append(self._snapshot_line(env, cycle, live, controllers, tracer))
            if parallel:
                live = list(env.agents)
            elif term[single] or trunc[single]:
                live = []
        if snapshots is not None and tracer is not None:
            if tracer.pending:  # the last cycles, when snapshot_every does not divide them
                snapshots.append(self._snapshot_line(env, cycle, tracer.pending, controllers,
                                                     tracer))
            snapshots[0] = rundir.dumps({**header, **tracer.tables()})
        for agent in live:  # stopped by experiment.max_cycles: the last observation counts too
            if agent in obs:
                controllers[agent].conclude(obs[agent])
        period = min(r.controller.control_period for r in active) if active else 0.0
        metrics: dict[str, Any] = {"seed": seed, "trial": trial, "trial_seed": ts,
                                   "cycles": cycle, "sim_time": round(cycle * period, 9),
                                   "robots": len(active), "reward": sum(rewards.values())}
        for robot in active:
            key = f"reward.{robot.group}"
            metrics[key] = metrics.get(key, 0.0) + rewards[robot.agent]
        totals: dict[str, int] = {}
        for counts in events.values():
            for name, n in counts.items():
                totals[name] = totals.get(name, 0) + n
        for name in sorted(totals):
            metrics[f"events.{name}"] = totals[name]
        for robot in active:
            te, tr = ended[robot.agent]
            outcome = {"cycles": float(cycle), "reward": rewards[robot.agent],
                       "terminated": float(te), "truncated": float(tr),
                       **{f"events.{n}": float(c) for n, c in events[robot.agent].items()}}
            robot.controller.end_trial(outcome)
        return metrics, log, snapshots

    @staticmethod
    def _snapshot_line(env: Any, cycle: int, live: Sequence[str],
                       controllers: Mapping[str, Controller], tracer: TraceLog) -> str:
        """A recorded cycle: the scene's snapshot, the behavior in control of each live robot
        (``labels``) and the trace entries since the previous line (see
        :mod:`ethogram.runner.tracelog`)."""
        labels = {a: controllers[a].trace.behavior for a in live}
        return rundir.dumps({"cycle": cycle, "snapshot": env.snapshot(), "labels": labels,
                             "trace": tracer.take()})

    def _commit(self, done: Done) -> None:
        """Make the trial durable, then move the resume point past it."""
        d = self.run_dir
        seed, trial = done.seed, done.trial
        if done.snapshots is not None:
            rundir.write_atomic(d / "snapshots" / f"seed-{seed}" / f"trial-{trial}.jsonl",
                                "\n".join(done.snapshots) + "\n")
        rundir.append_lines(d / rundir.EVENTS, [rundir.dumps_plain(e) for e in done.log])
        rundir.append_lines(d / rundir.LEARNERS, [rundir.learner_line(seed, trial, *record)
                                                  for record in done.records])
        rundir.append_lines(d / rundir.TIMING, [rundir.dumps(
            {"seed": seed, "trial": trial, "wall_time": round(done.wall, 6)})])
        rundir.append_lines(d / rundir.METRICS, [rundir.dumps(done.metrics)])
        last = trial == self.spec.trials - 1
        states = done.states
        if (trial + 1) % self.record.checkpoint_every == 0 or last:
            rundir.write_atomic(d / "checkpoints" / f"seed-{seed}-trial-{trial}.json",
                                rundir.dumps({"seed": seed, "trial": trial, "learners": states})
                                + "\n")
        if last:
            point = {"seed_index": done.seed_index + 1, "next_trial": 0, "robots": {}}
        else:
            point = {"seed_index": done.seed_index, "next_trial": trial + 1, "robots": {
                a: {"group": r["group"], "built_at": r["built_at"], "state": states[a],
                    "rng": r["rng"]} for a, r in done.robots.items()}}
        point["lengths"] = rundir.file_lengths(d)
        rundir.write_atomic(d / rundir.RESUME, rundir.dumps(point) + "\n")


def _refuse_non_empty(d: Path) -> None:
    if d.is_dir() and any(p.name != LOCK_FILE for p in d.iterdir()):
        raise UserError(f"--out: {d} exists and is not empty; continue it with --resume or "
                        f"choose another --out")


def _culprit(caller: Any, exc: BaseException) -> str:
    """The plugin whose hook implementation ``exc`` was raised in (deepest frame wins)."""
    codes = {impl.function.__code__: impl.plugin_name for impl in caller.get_hookimpls()
             if hasattr(impl.function, "__code__")}
    found = None
    tb = exc.__traceback__
    while tb is not None:
        found = codes.get(tb.tb_frame.f_code, found)
        tb = tb.tb_next
    if found is None:
        found = ", ".join(impl.plugin_name for impl in caller.get_hookimpls()) or "?"
    return found


def run_experiment(spec: ExperimentSpec, pm: PluginManager, run_dir: str | Path, *,
                   resume: bool = False, seeds: Sequence[int] | None = None,
                   trials: int | None = None, overrides: Mapping[str, Any] | None = None,
                   progress: Callable[[int, int, float, float], None] | None = None,
                   log: Sequence[str] = (), jobs: int = 1) -> RunResult:
    """Run ``spec`` into ``run_dir`` (see :class:`Runner`)."""
    runner = Runner(spec, pm, run_dir, seeds=seeds, trials=trials, overrides=overrides,
                    progress=progress, log=log, jobs=jobs)
    return runner.run(resume=resume)


def remove_run(run_dir: Path) -> None:
    """Delete a run directory (used by sweeps that restart a cell from scratch)."""
    shutil.rmtree(run_dir, ignore_errors=True)
