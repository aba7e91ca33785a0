"""Seed studies: the same plans over many seeds and settings, serially, on local processes or on Dask.

The GA is random, so one run per path (the paper's, and our seed-0 reproduction
table) cannot tell whether it is typical. :func:`study` plans every combination
of robots x paths x methods x formulations x weights x seeds and returns a
:class:`Study`: one record per plan, statistics per setting (success rate,
median and interquartile range), CSV / JSON files and a figure.

Plans run on any :class:`concurrent.futures.Executor`::

    import planar_redundant as pr
    s = pr.study(pr.PlanarRobot.default(), [pr.paper.line_path()], methods=("ga", "gps"), seeds=range(100))
    from planar_redundant.studies.study import ignore_sigint                 # workers leave Ctrl-C to the study
    with concurrent.futures.ProcessPoolExecutor(2, initializer=ignore_sigint) as pool:   # the local cores
        s = pr.study(robot, paths, seeds=range(100), executor=pool)
    client = distributed.Client("tcp://scheduler:8786")              # a Dask cluster
    s = pr.study(robot, paths, seeds=range(100), executor=client.get_executor())

Each task is small and picklable: the robot travels as its URDF text, tip and
tip offset (a robot built without a URDF travels pickled) and is rebuilt once
per worker process; the path and options travel as they are. Every plan gets
its own integer seed, so a record depends on its task only, never on which
worker ran it or in what order: the records are identical bit for bit, apart
from their times, whatever the executor.

For the paper's line and circle (the presets of :mod:`planar_redundant.studies.paper`)
the study uses the paper's set-up as :func:`planar_redundant.studies.paper.reproduce`
does: the paper's weights for the path, the start configuration
:data:`~planar_redundant.studies.paper.Q_INIT` on the paper's arm, and the 20 via points
as given (``deviation=None``); options given to :func:`study` replace these.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import csv
import hashlib
import inspect
import io
import json
import math
import pathlib
import pickle
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planar_redundant._io import atomic_write_text, decode, encode
from planar_redundant.errors import OptionsError, PlanarRedundantError
from planar_redundant.model.robot import PlanarRobot, default_urdf_path
from planar_redundant.optim import GAOptions, PatternSearchOptions
from planar_redundant.paths.path import Path
from planar_redundant.planning.fitness import Weights, check_weights
from planar_redundant.planning.planner import FORMULATIONS, METHODS, plan
from planar_redundant.planning.request import check_q_init
from planar_redundant.progress import ProgressBar
from planar_redundant.studies import paper

__all__ = ["DEFAULT_METHODS", "METRICS", "Study", "StudyInterrupted", "ignore_sigint", "parse_seeds", "study"]

FORMAT = "planar_redundant.study/1"
#: The GA-based methods, whose results depend on the seed.
DEFAULT_METHODS = ("ga", "gps", "gps+smooth")
#: Numbers of a record summarised by :meth:`Study.summary`: eq. (9)-(12) terms [m, rad^2], F, the worst
#: via point's error [m] and the plan's wall time [s].
METRICS = ("E_e", "max_error", "D_j", "F", "time")
#: Methods with a GA stage (a formulation and a seed); the others ignore both.
_GA_METHODS = ("ga", "gps", "gps+smooth")
#: Options a study sets itself, per task.
_OWN = ("robot", "path", "method", "seed", "progress")
_TERMS = ("E_e", "D_j", "V_e", "V_j", "F")
_UNITS = {"E_e": "m", "max_error": "m", "D_j": "rad^2", "F": "", "time": "s"}
_LABELS = {"E_e": "E_e", "max_error": "max error", "D_j": "D_j", "F": "F", "time": "time"}


class StudyInterrupted(KeyboardInterrupt):
    """Ctrl-C during a study; ``.study`` holds the records finished before it (``interrupted=True``)."""

    def __init__(self, study: Study) -> None:
        super().__init__("study interrupted")
        self.study = study


def ignore_sigint() -> None:
    """Initializer for worker processes: leave Ctrl-C to the process running the study.

    A terminal's Ctrl-C reaches every process of its group; workers that ignore it finish
    the plan they run while the study cancels the others and keeps what finished, instead
    of each worker dying with a traceback. SIGTERM and SIGHUP get their default action
    back (a forked worker would otherwise inherit its parent's handlers). Use
    ``ProcessPoolExecutor(n, initializer=ignore_sigint)``.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for name in ("SIGTERM", "SIGHUP"):
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), signal.SIG_DFL)


# -- tasks ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _RobotSpec:
    """What a worker needs to rebuild a robot: its URDF text, tip and tip offset [m] (or the pickled robot)."""

    key: str
    urdf_xml: str | None
    tip: str
    tip_offset: tuple[float, float, float]
    pickled: bytes | None = None

    @classmethod
    def of(cls, robot: PlanarRobot) -> _RobotSpec:
        offset = tuple(float(v) for v in robot.tip_offset)
        if robot.urdf_xml is not None:
            digest = hashlib.sha256(robot.urdf_xml.encode("utf-8"))
            digest.update(repr((robot.tip, offset)).encode())
            return cls(digest.hexdigest(), robot.urdf_xml, robot.tip, offset)  # type: ignore[arg-type]
        data = pickle.dumps(robot)
        return cls(hashlib.sha256(data).hexdigest(), None, robot.tip, offset, data)  # type: ignore[arg-type]

    def build(self) -> PlanarRobot:
        if self.urdf_xml is not None:
            return PlanarRobot.from_urdf(self.urdf_xml, tip=self.tip, tip_offset=self.tip_offset)
        assert self.pickled is not None
        return pickle.loads(self.pickled)


@dataclass(frozen=True)
class _Task:
    """One plan: its place in the study, the labels of its record and plan()'s arguments."""

    index: int
    labels: dict[str, Any]
    robot: _RobotSpec
    path: Path
    method: str
    seed: int
    options: dict[str, Any]


#: Robots rebuilt in this process, by their spec's key and thread (a worker rebuilds each robot once;
#: a PlanarRobot holds Pinocchio's Data, which two threads must not share, e.g. a Dask worker with several threads).
_ROBOTS: dict[tuple[str, int], PlanarRobot] = {}
_ROBOT_CACHE_SIZE = 16


def _robot(spec: _RobotSpec) -> PlanarRobot:
    key = (spec.key, threading.get_ident())
    robot = _ROBOTS.get(key)
    if robot is None:
        if len(_ROBOTS) >= _ROBOT_CACHE_SIZE:
            _ROBOTS.clear()
        robot = _ROBOTS[key] = spec.build()
    return robot


def _run(task: _Task) -> dict[str, Any]:
    """Plan one task (in whichever process runs it) and return its record; an error becomes the record's ``error``."""
    start = time.perf_counter()
    try:
        result = plan(_robot(task.robot), task.path, task.method, seed=task.seed, **task.options)
    except Exception as exc:  # a failed plan is a record, not a crashed study (Ctrl-C still stops it)
        return _failure(task, exc, time.perf_counter() - start)
    elapsed = time.perf_counter() - start
    errors = result.errors
    record = dict(task.labels)
    record.update(success=bool(result.success), **{k: float(result.terms[k]) for k in _TERMS})
    record.update(max_error=float(errors.max()), nfev=int(result.nfev), time=elapsed, error="")
    return _ordered(record)


def _failure(task: _Task, exc: BaseException, elapsed: float) -> dict[str, Any]:
    record = dict(task.labels)
    record.update(success=False, **{k: math.nan for k in _TERMS})
    record.update(max_error=math.nan, nfev=0, time=elapsed, error=_one_line(f"{type(exc).__name__}: {exc}"))
    return _ordered(record)


_ORDER = (
    "robot",
    "path",
    "method",
    "formulation",
    "weights",
    "seed",
    "success",
    "E_e",
    "max_error",
    "D_j",
    "V_e",
    "V_j",
    "F",
    "nfev",
    "time",
    "error",
)


def _ordered(record: dict[str, Any]) -> dict[str, Any]:
    return {k: record[k] for k in _ORDER if k in record}


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


# -- the study --------------------------------------------------------------------------------
def study(
    robot: PlanarRobot | Sequence[PlanarRobot] | None,
    paths: Path | Sequence[Path] | None = None,
    methods: str | Sequence[str] = DEFAULT_METHODS,
    seeds: int | Iterable[int] = range(100),
    executor: cf.Executor | None = None,
    *,
    progress: bool | Callable[[dict[str, Any]], None] | None = None,
    **plan_options: Any,
) -> Study:
    """Plan every combination of robots x paths x methods x formulations x weights x seeds.

    Args:
        robot: An arm, a list of arms, or None for the paper's (``PlanarRobot.default()``).
        paths: A path or a list; None for the paper's line and circle.
        methods: Method names of :data:`~planar_redundant.planning.planner.METHODS`; the GA-based three by default.
        seeds: Integer seeds >= 0, one plan each (``range(100)`` by default); a single int is one seed.
        executor: Where plans run: None in this process, one after the other; any
            :class:`concurrent.futures.Executor` otherwise, e.g. a ``ProcessPoolExecutor`` or
            ``distributed.Client(...).get_executor()`` (the caller keeps and closes it).
        progress: A bar counting plans on stderr: None draws it when stderr is a terminal, True
            always, False never; a callable gets ``{"stage": "study", "done", "total", "failed"}`` instead.
        **plan_options: Passed to :func:`planar_redundant.plan` (``ga_options``, ``tolerance``,
            ``deviation``...). ``formulation`` may be a list of formulations and ``weights`` a
            list of weight tuples: each value is one more setting of the study. For the paper's
            paths, weights, ``q_init`` and ``deviation`` not given follow the paper (see the module docstring).

    Returns:
        The :class:`Study`, records in task order (robot, path, method, formulation, weights, seed).

    Raises:
        OptionsError: Bad robots, paths, methods, seeds, executor or option names (before any plan).
        StudyInterrupted: Ctrl-C; its ``.study`` holds the records finished so far.
    """
    robots = _robots(robot)
    path_list = _paths(paths)
    method_list = _methods(methods)
    seed_list = _seeds(seeds)
    if executor is not None and not isinstance(executor, cf.Executor):
        raise OptionsError(
            "executor",
            type(executor).__name__,
            "None (serial) or a concurrent.futures.Executor, e.g. ProcessPoolExecutor(2) or "
            "distributed.Client(...).get_executor()",
        )
    if not (progress is None or isinstance(progress, bool) or callable(progress)):
        raise OptionsError("progress", type(progress).__name__, "None, True, False or a callable taking a dict")
    formulations = _formulations(plan_options.pop("formulation", "sequential"))
    several_weights = _several_weights(plan_options.get("weights"))
    weight_list: list[Weights | None] = (
        [check_weights(w) for w in plan_options.pop("weights")]
        if several_weights
        else ([check_weights(plan_options.pop("weights"))] if "weights" in plan_options else [None])
    )
    _check_options(plan_options, robots)

    robot_labels = _unique([r.name for r in robots])
    path_labels = _unique([p.name for p in path_list])
    varying = (("robot",) if len(robots) > 1 else ()) + (("weights",) if several_weights else ())
    tasks = _tasks(
        list(zip(robots, robot_labels, strict=True)),
        list(zip(path_list, path_labels, strict=True)),
        method_list,
        formulations,
        weight_list,
        seed_list,
        plan_options,
        varying,
    )
    meta: dict[str, Any] = {
        "robots": robot_labels,
        "paths": path_labels,
        "methods": method_list,
        "formulations": formulations,
        "seeds": _describe_seeds(seed_list),
        "options": {k: repr(v) for k, v in sorted(plan_options.items())},
        "executor": "serial" if executor is None else type(executor).__name__,
    }
    counter = _Counter(len(tasks), progress)
    start = time.perf_counter()
    try:
        records = _serial(tasks, counter) if executor is None else _parallel(tasks, executor, counter)
    except _Stopped as stop:
        counter.close()
        meta["wall_time"] = time.perf_counter() - start
        raise StudyInterrupted(Study(stop.records, varying, len(tasks), True, meta)) from None
    counter.close()
    meta["wall_time"] = time.perf_counter() - start
    return Study(records, varying, len(tasks), False, meta)


def _tasks(
    robots: list[tuple[PlanarRobot, str]],
    paths: list[tuple[Path, str]],
    methods: list[str],
    formulations: list[str],
    weight_list: list[Weights | None],
    seeds: list[int],
    plan_options: dict[str, Any],
    varying: tuple[str, ...],
) -> list[_Task]:
    """One task per robot x path x method x formulation x weights x seed, in that order, with its labels."""
    tasks: list[_Task] = []
    for robot_obj, robot_label in robots:
        spec = _RobotSpec.of(robot_obj)
        paper_arm = _is_paper_arm(robot_obj)
        for path, path_label in paths:
            for method in methods:
                # Methods without a GA stage have neither a formulation nor a seed: one formulation for them.
                for formulation in formulations if method in _GA_METHODS else [""]:
                    for w in weight_list:
                        options = _setting_options(plan_options, path, paper_arm, method, formulation, w)
                        for seed in seeds:
                            labels: dict[str, Any] = {
                                "path": path_label,
                                "method": method,
                                "formulation": formulation,
                                "seed": seed,
                            }
                            if "robot" in varying:
                                labels["robot"] = robot_label
                            if "weights" in varying:
                                labels["weights"] = w.as_tuple()  # type: ignore[union-attr]
                            tasks.append(_Task(len(tasks), labels, spec, path, method, seed, options))
    return tasks


def _setting_options(
    plan_options: dict[str, Any], path: Path, paper_arm: bool, method: str, formulation: str, w: Weights | None
) -> dict[str, Any]:
    """``plan()``'s options for one setting: the study's, its formulation and weights, and for the paper's
    paths the paper's weights, its 20 via points (no deviation bound) and, on the paper's arm, its q_init."""
    options = dict(plan_options)
    preset = _is_paper_path(path)
    if method in _GA_METHODS:
        options["formulation"] = formulation
    if w is not None:
        options["weights"] = w
    elif preset:
        options["weights"] = paper.weights_for(path)
    if preset:
        options.setdefault("deviation", None)  # the paper's 20 via points
        if paper_arm:
            options.setdefault("q_init", paper.Q_INIT)
    return options


class _Stopped(Exception):
    def __init__(self, records: list[dict[str, Any]]) -> None:
        super().__init__("stopped")
        self.records = records


def _serial(tasks: list[_Task], counter: _Counter) -> list[dict[str, Any]]:
    records: list[dict[str, Any]] = []
    try:
        for task in tasks:
            records.append(_run(task))
            counter.add(records[-1])
    except KeyboardInterrupt:  # PlanInterrupted included: the interrupted plan is not finished
        raise _Stopped(records) from None
    return records


def _parallel(tasks: list[_Task], executor: cf.Executor, counter: _Counter) -> list[dict[str, Any]]:
    futures: dict[cf.Future, _Task] = {}
    done: dict[int, dict[str, Any]] = {}
    try:
        for task in tasks:
            try:
                futures[executor.submit(_run, task)] = task
            except RuntimeError as exc:  # "cannot schedule new futures after shutdown"
                for future in futures:
                    future.cancel()
                raise OptionsError(
                    "executor", type(executor).__name__, f"an executor that accepts tasks ({_one_line(str(exc))})"
                ) from None
        for future in cf.as_completed(futures):
            task = futures[future]
            try:
                record = future.result()
            except cf.CancelledError:
                continue
            except (
                Exception
            ) as exc:  # the task never ran to its end: a worker died, the pool broke, the scheduler lost it
                record = _failure(task, exc, math.nan)
            done[task.index] = record
            counter.add(record)
    except KeyboardInterrupt:
        # Cancel what has not run (a Dask future's cancel() also cancels its task on the cluster) and keep what finished.
        for future in futures:
            future.cancel()
        for future, task in futures.items():
            if (
                task.index not in done
                and future.done()
                and not future.cancelled()
                and future.exception(timeout=0) is None
            ):
                done[task.index] = future.result()
        raise _Stopped([done[i] for i in sorted(done)]) from None
    return [done[i] for i in sorted(done)]


class _Counter:
    """Counts finished plans; a bar on stderr (only on a terminal unless forced) or a callback."""

    def __init__(self, total: int, progress: bool | Callable[[dict[str, Any]], None] | None) -> None:
        self.total, self.done, self.failed = total, 0, 0
        self.callback = progress if callable(progress) and not isinstance(progress, bool) else None
        self.bar = ProgressBar(sys.stderr, enabled=None if progress is None else progress is True)
        self.start = time.monotonic()
        self._last = -math.inf

    def add(self, record: dict[str, Any]) -> None:
        self.done += 1
        self.failed += bool(record["error"])
        if self.callback is not None:
            self.callback({"stage": "study", "done": self.done, "total": self.total, "failed": self.failed})
        if not self.bar.enabled:
            return
        now = time.monotonic()
        if now - self._last < 0.1 and self.done < self.total:
            return
        self._last = now
        filled = round(20 * self.done / max(self.total, 1))
        rate = self.done / max(now - self.start, 1e-9)
        line = f"study  {self.done:>{len(str(self.total))}}/{self.total} plans  [{'#' * filled}{'-' * (20 - filled)}]  {rate:.2f} plans/s"
        if self.failed:
            line += f"  {self.failed} failed"
        try:
            self.bar._write(line)
        except (OSError, ValueError):  # a terminal gone away (EIO) or closed: the study goes on without its bar
            self.bar.enabled = False

    def close(self) -> None:
        with contextlib.suppress(OSError, ValueError):
            self.bar.close()


# -- checks -----------------------------------------------------------------------------------
def _robots(robot: Any) -> list[PlanarRobot]:
    if robot is None:
        return [PlanarRobot.default()]
    if isinstance(robot, PlanarRobot):
        return [robot]
    if isinstance(robot, (list, tuple)) and robot and all(isinstance(r, PlanarRobot) for r in robot):
        return list(robot)
    raise OptionsError(
        "robot", _what(robot, PlanarRobot), "a PlanarRobot, a non-empty list of them, or None (the paper's arm)"
    )


def _what(value: Any, kind: type) -> str:
    """A short name of what was given: the type, or for a list the first item that is not a ``kind``."""
    if isinstance(value, (list, tuple)):
        bad = [(i, v) for i, v in enumerate(value) if not isinstance(v, kind)]
        return f"item {bad[0][0]} of type {type(bad[0][1]).__name__}" if bad else "an empty list"
    return type(value).__name__


def _paths(paths: Any) -> list[Path]:
    if paths is None:
        return [paper.line_path(), paper.circle_path()]
    if isinstance(paths, Path):
        return [paths]
    if isinstance(paths, (list, tuple)) and paths and all(isinstance(p, Path) for p in paths):
        return list(paths)
    raise OptionsError(
        "paths",
        _what(paths, Path),
        "a planar_redundant.Path, a non-empty list of them, or None (the paper's line and circle)",
    )


def _methods(methods: Any) -> list[str]:
    items = [methods] if isinstance(methods, str) else methods
    if not isinstance(items, (list, tuple)) or not items or not all(isinstance(m, str) and m in METHODS for m in items):
        raise OptionsError("methods", methods, f"a non-empty list of {list(METHODS)}")
    return list(dict.fromkeys(items))


def _formulations(value: Any) -> list[str]:
    items = [value] if isinstance(value, str) else value
    if (
        not isinstance(items, (list, tuple))
        or not items
        or not all(isinstance(f, str) and f in FORMULATIONS for f in items)
    ):
        raise OptionsError("formulation", value, f"one of {list(FORMULATIONS)} or a non-empty list of them")
    return list(dict.fromkeys(items))


def _seeds(seeds: Any) -> list[int]:
    items = [seeds] if isinstance(seeds, (int, np.integer)) and not isinstance(seeds, bool) else seeds
    try:
        values = list(items)
    except TypeError:
        values = None
    if not values or not all(
        isinstance(s, (int, np.integer)) and not isinstance(s, (bool, np.bool_)) and s >= 0 for s in values
    ):
        raise OptionsError(
            "seeds", seeds, "integers >= 0, e.g. range(100) (one plan per seed; None is refused: one seed, one result)"
        )
    values = [int(s) for s in values]
    if len(set(values)) != len(values):
        raise OptionsError("seeds", seeds, "distinct seeds (a repeated seed repeats its plan bit for bit)")
    return values


def _several_weights(weights: Any) -> bool:
    """A list of weight tuples (one setting each), rather than one tuple of four numbers."""
    if weights is None or isinstance(weights, (Weights, str, bytes, dict)):
        return False
    try:
        items = list(weights)
    except TypeError:
        return False
    if items and all(
        isinstance(w, Weights) or (isinstance(w, (list, tuple, np.ndarray)) and not isinstance(w, str)) for w in items
    ):
        return True
    return False


def _check_options(options: dict[str, Any], robots: list[PlanarRobot]) -> None:
    """Refuse option names plan() does not take and check the options that are cheap to check, before any plan."""
    accepted = [p for p in inspect.signature(plan).parameters if p not in _OWN]
    for name in options:
        if name in _OWN:
            raise OptionsError(
                name,
                options[name],
                f"not a study option: study() sets {name} itself (use robot, paths, methods, seeds)",
            )
        if name not in accepted:
            raise OptionsError("plan option", name, f"one of plan()'s options {accepted}")
    if options.get("ga_options") is not None and not isinstance(options["ga_options"], GAOptions):
        raise OptionsError("ga_options", type(options["ga_options"]).__name__, "a GAOptions")
    if options.get("ps_options") is not None and not isinstance(options["ps_options"], PatternSearchOptions):
        raise OptionsError("ps_options", type(options["ps_options"]).__name__, "a PatternSearchOptions")
    if options.get("q_init") is not None:
        for r in robots:
            check_q_init(r, options["q_init"])


def _unique(names: list[str]) -> list[str]:
    """The names, with ``#2``, ``#3``... added to repeats so that every setting has its own label."""
    seen: dict[str, int] = {}
    out = []
    for name in names:
        seen[name] = seen.get(name, 0) + 1
        out.append(name if seen[name] == 1 else f"{name}#{seen[name]}")
    return out


def _is_paper_path(path: Path) -> bool:
    """The paper's line or circle (the presets of pr.paper, same via points and times)."""
    for preset in (paper.line_path(), paper.circle_path()):
        if (
            path.name == preset.name
            and np.array_equal(path.points, preset.points)
            and np.array_equal(path.times, preset.times)
        ):
            return True
    return False


def _is_paper_arm(robot: PlanarRobot) -> bool:
    """The shipped 0.4 / 0.3 / 0.3 m arm tracking tool0's origin, for which Q_INIT is the paper's start."""
    try:
        shipped = default_urdf_path().read_text()
    except OSError:
        return False
    return robot.urdf_xml == shipped and robot.tip == "tool0" and not np.any(robot.tip_offset)


def _describe_seeds(seeds: list[int]) -> str:
    if len(seeds) > 1 and seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}:{seeds[-1] + 1}"
    return ",".join(str(s) for s in seeds)


def parse_seeds(text: str) -> list[int]:
    """Seeds from ``a:b`` (``range(a, b)``), a single integer, or a comma list ``1,5,9``.

    Raises:
        OptionsError: Anything else, an empty range, negative or repeated seeds.
    """
    expected = "a:b (seeds a to b-1), an integer, or a comma list like 1,5,9 of integers >= 0"
    s = str(text).strip()
    try:
        bounds = [int(v) for v in s.split(":")] if ":" in s else None
        values = [int(v) for v in s.split(",")] if bounds is None else []
    except ValueError:
        raise OptionsError("seeds", text, expected) from None
    if bounds is not None:
        if len(bounds) != 2 or bounds[0] < 0 or bounds[1] <= bounds[0]:
            raise OptionsError("seeds", text, expected + " (with 0 <= a < b)")
        return list(range(bounds[0], bounds[1]))
    if any(v < 0 for v in values) or len(set(values)) != len(values):
        raise OptionsError("seeds", text, expected + " (distinct)")
    return values


# -- results ----------------------------------------------------------------------------------
@dataclass
class Study:
    """The records of a seed study and their statistics.

    Attributes:
        records: One dict per plan, in task order: ``path``, ``method``, ``formulation``
            (``""`` for methods without a GA), ``seed``, ``success`` (every via point within the
            plan's tolerance, 1e-9 m by default), ``E_e`` [m], ``max_error`` [m], ``D_j``, ``V_e``,
            ``V_j`` [rad^2], ``F``, ``nfev``, ``time`` (wall time of the plan [s], in its worker)
            and ``error`` (``"Type: message"`` of a plan that raised, its numbers NaN; ``""``
            otherwise); plus ``robot`` (its name) when several robots were studied and
            ``weights`` (C1..C4) when several weight tuples were.
        varying: The optional keys present in the records (``"robot"``, ``"weights"``).
        total: Plans the study set out to make (``len(records)`` unless interrupted).
        interrupted: Ctrl-C stopped the study; ``records`` are the plans finished before it.
        meta: Robots, paths, methods, seeds, the options given (as repr), executor and wall time [s].
    """

    records: list[dict[str, Any]]
    varying: tuple[str, ...] = ()
    total: int = 0
    interrupted: bool = False
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def group_keys(self) -> tuple[str, ...]:
        """The record keys of one setting (everything but the seed)."""
        return tuple(
            k
            for k in ("robot", "path", "method", "formulation", "weights")
            if k in ("path", "method", "formulation") or k in self.varying
        )

    def summary(self) -> list[dict[str, Any]]:
        """Statistics per setting (robot x path x method x formulation x weights), in record order.

        Each row holds the setting's keys, ``plans`` (records), ``errors`` (plans that raised),
        ``success_rate`` (successes / plans, raised plans counting as failures), and for each of
        :data:`METRICS` ``<metric>_median``, ``<metric>_q25``, ``<metric>_q75`` and
        ``<metric>_iqr`` (q75 - q25), ``<metric>_min`` and ``<metric>_max``, over the plans that
        did not raise (numpy's linear percentiles; NaN when every plan raised).
        """
        groups: dict[tuple, list[dict[str, Any]]] = {}
        keys = self.group_keys
        for r in self.records:
            groups.setdefault(tuple(r[k] for k in keys), []).append(r)
        rows = []
        for key, recs in groups.items():
            row: dict[str, Any] = dict(zip(keys, key, strict=True))
            ok = [r for r in recs if not r["error"]]
            row.update(
                plans=len(recs),
                errors=len(recs) - len(ok),
                success_rate=sum(bool(r["success"]) for r in recs) / len(recs),
            )
            for m in METRICS:
                values = np.array([r[m] for r in ok], dtype=float)
                values = values[np.isfinite(values)]
                if values.size:
                    low, q25, median, q75, high = (float(v) for v in np.percentile(values, [0, 25, 50, 75, 100]))
                else:
                    low = q25 = median = q75 = high = math.nan
                row.update(
                    {
                        f"{m}_median": median,
                        f"{m}_q25": q25,
                        f"{m}_q75": q75,
                        f"{m}_iqr": q75 - q25,
                        f"{m}_min": low,
                        f"{m}_max": high,
                    }
                )
            rows.append(row)
        return rows

    def to_markdown(self) -> str:
        """The summary as a Markdown table: success rate, median [q25, q75] of E_e, max error, D_j and time, and the worst max error."""
        keys = self.group_keys
        head = [
            *keys,
            "plans",
            "success",
            *(
                f"{_LABELS[m]} median [q25, q75]{f' [{_UNITS[m]}]' if _UNITS[m] else ''}"
                for m in ("E_e", "max_error", "D_j", "time")
            ),
            "worst max error [m]",
        ]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for row in self.summary():
            cells = [_cell(row[k]) for k in keys]
            rate = f"{row['success_rate'] * 100:.0f} %" + (f" ({row['errors']} raised)" if row["errors"] else "")
            cells += [str(row["plans"]), rate]
            for m in ("E_e", "max_error", "D_j", "time"):
                fmt = ".2e" if m in ("E_e", "max_error") else (".4f" if m == "D_j" else ".3f")
                cells.append(f"{row[m + '_median']:{fmt}} [{row[m + '_q25']:{fmt}}, {row[m + '_q75']:{fmt}}]")
            cells.append(f"{row['max_error_max']:.2e}")
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.to_markdown()

    def save(self, directory: str | pathlib.Path, name: str = "study") -> list[pathlib.Path]:
        """Write ``<name>.csv`` (the records), ``<name>.json`` (records, summary, meta) and ``<name>.md`` (the summary table).

        Each file is written atomically (see :func:`planar_redundant._io.atomic_write_text`):
        a reader never sees half a file, an interrupted save leaves the previous one.
        Floats are written with ``repr`` (they read back bit for bit); NaN as ``nan`` in the
        CSV and ``"nan"`` in the JSON; ``weights`` as ``C1 C2 C3 C4`` in the CSV.

        Returns:
            The three paths.
        """
        if not isinstance(name, str) or not name or "/" in name or name.startswith("."):
            raise OptionsError("name", name, "a file name stem such as 'study'")
        out = pathlib.Path(directory)
        if out.exists() and not out.is_dir():
            raise OptionsError("directory", str(out), "a directory (it exists and is not one)")
        csv_text = self.to_csv()
        doc = {
            "format": FORMAT,
            "total": self.total,
            "interrupted": self.interrupted,
            "varying": list(self.varying),
            "meta": encode(self.meta),
            "summary": encode(self.summary()),
            "records": encode(self.records),
        }
        status = (
            f"interrupted: {len(self.records)} of {self.total} plans"
            if self.interrupted
            else f"{len(self.records)} plans"
        )
        md = f"Seed study ({status}); seeds {self.meta.get('seeds', '?')}.\n\n{self.to_markdown()}\n"
        return [
            atomic_write_text(out / f"{name}.csv", csv_text),
            atomic_write_text(out / f"{name}.json", json.dumps(doc, indent=1) + "\n"),
            atomic_write_text(out / f"{name}.md", md),
        ]

    def to_csv(self) -> str:
        """The records as CSV text, one row per plan (columns in record order)."""
        columns = (
            [k for k in _ORDER if k in self.records[0]]
            if self.records
            else [k for k in _ORDER if k not in ("robot", "weights")]
        )
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(columns)
        for r in self.records:
            writer.writerow([_csv_value(r[c]) for c in columns])
        return buffer.getvalue()

    @classmethod
    def load(cls, filename: str | pathlib.Path) -> Study:
        """Read a study back from the JSON written by :meth:`save` (records bit for bit)."""
        try:
            doc = json.loads(pathlib.Path(filename).read_text())
            if doc.get("format") != FORMAT:
                raise PlanarRedundantError(f"{filename}: format {doc.get('format')!r}, expected {FORMAT!r}")
            records = [_decode_record(r) for r in doc["records"]]
            return cls(records, tuple(doc["varying"]), int(doc["total"]), bool(doc["interrupted"]), decode(doc["meta"]))
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
            raise PlanarRedundantError(f"{filename}: not a study file ({type(exc).__name__}: {exc})") from None

    def figure(self, metrics: Sequence[str] = ("E_e", "max_error", "D_j", "time")) -> Any:
        """Distributions per method on a log axis: one row per setting but the method, one column per metric.

        Each panel shows a box (quartiles, whiskers at 1.5 IQR) and every plan's value per method;
        values <= 0 are drawn at 1e-17. Returns a :class:`matplotlib.figure.Figure` (Agg canvas);
        matplotlib is imported on the first call.
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        metrics = list(metrics)
        if not metrics or not all(m in METRICS for m in metrics):
            raise OptionsError("metrics", metrics, f"a non-empty list of {list(METRICS)}")
        keys = [k for k in self.group_keys if k != "method"]
        settings: dict[tuple, dict[str, list[dict[str, Any]]]] = {}
        for r in self.records:
            if r["error"]:
                continue
            settings.setdefault(tuple(r[k] for k in keys), {}).setdefault(r["method"], []).append(r)
        rows = max(len(settings), 1)
        fig = Figure(figsize=(3.6 * len(metrics), 2.8 * rows), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(rows, len(metrics), squeeze=False)
        floor = 1e-17
        for i, (setting, by_method) in enumerate(settings.items()):
            label = ", ".join(_cell(v) for v in setting if v != "")
            methods = list(by_method)
            for j, m in enumerate(metrics):
                ax = axes[i][j]
                data = [np.maximum(np.array([r[m] for r in by_method[meth]], dtype=float), floor) for meth in methods]
                ax.boxplot(data, showfliers=False)
                for k, values in enumerate(data, start=1):
                    # Points spread evenly across the box's width (no random jitter: the figure is reproducible).
                    offsets = np.linspace(-0.2, 0.2, values.size) if values.size > 1 else np.zeros(1)
                    ax.plot(k + offsets, values, ".", ms=3, alpha=0.5)
                ax.set_xticks(range(1, len(methods) + 1), methods)
                ax.set_yscale("log")
                unit = f" [{_UNITS[m]}]" if _UNITS[m] else ""
                ax.set_title(f"{label}: {_LABELS[m]}{unit}", fontsize=9)
                ax.grid(True, which="major", axis="y", alpha=0.3)
        n = len(self.records)
        fig.suptitle(
            f"Seed study: {n} plans" + (f" of {self.total} (interrupted)" if self.interrupted else ""), fontsize=10
        )
        return fig


def _cell(value: Any) -> str:
    if isinstance(value, tuple):
        return " ".join(f"{v:g}" for v in value)
    return str(value) if value != "" else "-"


def _csv_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    if isinstance(value, tuple):
        return " ".join(repr(float(v)) for v in value)
    return str(value)


def _decode_record(r: dict[str, Any]) -> dict[str, Any]:
    out = decode(r)
    for k in (*_TERMS, "max_error", "time"):
        out[k] = float(out[k])
    if "weights" in out:
        out["weights"] = tuple(float(v) for v in out["weights"])
    return _ordered(out)
