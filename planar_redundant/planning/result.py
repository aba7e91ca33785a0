"""The result of planning: joints at every via point, their errors and how they were found.

A :class:`Plan` is plain data: it saves to JSON and loads back bit for bit, and
saving is atomic (the encoding and the writes are :mod:`planar_redundant._io`'s:
floats with ``repr``, NaN and inf as strings, the file renamed into place). The
file format is ``FORMAT``; :meth:`Plan.load` also reads the older
``READABLE_FORMATS``. This module only describes results; the planner
(:mod:`planar_redundant.planning.planner`) makes them.
"""

from __future__ import annotations

import json
import os
import pathlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planar_redundant._io import (
    atomic_write_chunks,
    atomic_write_text,
    compact_json_chunks,
    joint_trajectory_json,
    trajectory_csv,
)
from planar_redundant._io import decode as _decode
from planar_redundant._io import encode as _encode
from planar_redundant._validate import real
from planar_redundant.errors import OptionsError, PlanarRedundantError
from planar_redundant.motion.motion import Motion
from planar_redundant.obstacles.scene import Contact
from planar_redundant.obstacles.shapes import obstacle_from_dict
from planar_redundant.paths.path import Path

__all__ = ["Plan", "Stage"]

FORMAT = "planar_redundant.plan/2"
#: The most samples a trajectory export holds (a 100 Hz export of 2.7 hours; about 200 MB of CSV for 6 joints).
MAX_EXPORT_SAMPLES = 1_000_000
#: Formats :meth:`Plan.load` reads: version 1 files have no motion (it is rebuilt from the via points).
READABLE_FORMATS = ("planar_redundant.plan/1", FORMAT)


#: Plans with more via points than this are saved as compact JSON (see :meth:`Plan.save`).
COMPACT_ABOVE = 2000

@dataclass
class Stage:
    """One optimisation or solver stage of a plan.

    Attributes:
        method: ``"ga"``, ``"gps"``, ``"pinv"``, ``"analytic"``, ``"smooth"`` ...
        nfev: Objective evaluations (configurations evaluated, summed over problems).
        nit: Iterations or generations.
        wall_time: Seconds spent in the stage.
        exit_reason: Why it stopped.
        history: Small per-iteration arrays (e.g. best and mean fitness).
        info: Anything else worth keeping (options, per-problem counts).
    """

    method: str
    nfev: int = 0
    nit: int = 0
    wall_time: float = 0.0
    exit_reason: str = ""
    history: dict[str, np.ndarray] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "nfev": int(self.nfev),
            "nit": int(self.nit),
            "wall_time": float(self.wall_time),
            "exit_reason": self.exit_reason,
            "history": {str(k): _encode(np.asarray(v)) for k, v in self.history.items()},
            "info": _encode(self.info),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Stage:
        """Inverse of :meth:`to_dict`; PlanarRedundantError for anything else."""
        # History arrays keep the dtype JSON gives them (ints stay ints), except that
        # lists holding "nan" / "inf" become floats.
        try:
            return cls(
                d["method"],
                int(d["nfev"]),
                int(d["nit"]),
                float(d["wall_time"]),
                d["exit_reason"],
                {k: np.asarray(_decode(v)) for k, v in d["history"].items()},
                _decode(d["info"]),
            )
        except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
            raise PlanarRedundantError(f"malformed plan stage: {type(exc).__name__}: {exc}") from None


@dataclass
class Plan:
    """Joint configurations at the via points of a path.

    Attributes:
        robot_name: Name of the robot.
        joint_names: Order of the columns of ``q``.
        method: Planning method (``"analytic"``, ``"ga"``, ``"gps"``, ``"pinv"``, ``"gps+smooth"``).
        path: The path that was tracked.
        q: (n, n_joints) joints at the via points [rad or m].
        positions: (n, 2) tip positions reached [m].
        q_init: (n_joints,) configuration before the first via point.
        terms: ``E_e``, ``D_j``, ``V_e``, ``V_j`` and the weighted ``F`` of eq. (8).
        weights: (C1, C2, C3, C4).
        formulation: ``"trajectory"``, ``"sequential"`` or ``""`` for non-GA methods.
        stages: What each stage did.
        success: Every via point tracked to within ``tolerance``.
        message: Why not, when not.
        seed: The seed used (None when not random).
        interrupted: The run was stopped early (Ctrl-C); ``q`` is the best so far.
        tolerance: Largest error [m] allowed at every via point for ``success`` (not a bound on the sum E_e).
        motion: The motion the arm executes (see :mod:`planar_redundant.motion.motion`); None for a
            plan without one (version 1 files): the monotone cubic through the via points at
            the path's times is used then.
        inserted: (n,) True at the via points the planner inserted to bound the deviation; None if none.
        deviation: Largest distance of the tip from the desired path along the motion [m], measured
            at 1 kHz (None when not measured).
        limits: The arm's joint limits when planned: ``lower``, ``upper`` [rad or m], ``velocity``
            [rad/s or m/s] (inf where the URDF gives none), and after retiming the
            ``retime_velocity`` / ``retime_acceleration`` limits used.
        obstacles: The obstacles planned around (:mod:`planar_redundant.obstacles`); empty for none.
        clearance: The clearance asked for [m]; None when the plan was made without collision checks.
        min_clearance: The closest approach measured along the motion (1 kHz and at least 64
            samples per segment): distance [m], link, obstacle (or other link), time [s] and segment;
            None without collision checks.
        link_radius: The capsule radius [m] used for links (None: the URDF's collision geometry or 0).
        violations: The promises the finished motion breaks (:func:`planar_redundant.planning.contract.check`), one
            dict each: ``kind`` (tracking, deviation, position, velocity, acceleration, clearance), ``amount``,
            ``limit``, ``time`` [s], ``where`` (the user's via point or segment, a joint, a pair) and
            ``message``; empty for a success.
    """

    robot_name: str
    joint_names: list[str]
    method: str
    path: Path
    q: np.ndarray
    positions: np.ndarray
    q_init: np.ndarray
    terms: dict[str, float]
    weights: tuple[float, float, float, float]
    formulation: str = ""
    stages: list[Stage] = field(default_factory=list)
    success: bool = True
    message: str = ""
    seed: int | None = None
    interrupted: bool = False
    tolerance: float = 1e-9
    motion: Motion | None = None
    inserted: np.ndarray | None = None
    deviation: float | None = None
    limits: dict[str, Any] = field(default_factory=dict)
    obstacles: tuple[Any, ...] = ()
    clearance: float | None = None
    min_clearance: Contact | None = None
    link_radius: float | None = None
    violations: list[dict[str, Any]] = field(default_factory=list)

    @property
    def targets(self) -> np.ndarray:
        """(n, 2) desired via points [m]."""
        return self.path.points

    @property
    def trajectory(self) -> Motion:
        """The motion :meth:`sample` evaluates (built from the via points when the plan has none stored)."""
        if self.motion is not None:
            return self.motion
        return Motion.through(self.path.times, np.asarray(self.q, dtype=float))

    @property
    def times(self) -> np.ndarray:
        """(n,) arrival times at the plan's via points [s] (the path's times unless the plan was retimed)."""
        if self.motion is None:
            return self.path.times
        return self.motion.arrival_times

    @property
    def duration(self) -> float:
        """Length of the motion [s]."""
        return self.trajectory.duration

    def sample(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The motion the arm executes at times ``t`` [s], in [0, duration].

        Returns:
            ``(q, qd, qdd)``, each (len(t), n_joints) [rad, rad/s, rad/s^2 or m, m/s, m/s^2].

        Raises:
            OptionsError: Times that are not finite or lie outside [0, duration].
        """
        arr = np.atleast_1d(np.asarray(t, dtype=float)) if _numeric(t) else None
        duration = self.duration
        if (
            arr is None
            or arr.ndim != 1
            or not np.all(np.isfinite(arr))
            or np.any(arr < 0)
            or np.any(arr > duration * (1 + 1e-12))
        ):
            raise OptionsError("t", t, f"finite times [s] in [0, {duration:g}] (the plan's duration)")
        return self.trajectory.sample(arr)

    def check_arm(self, robot: Any) -> None:
        """Raise :class:`~planar_redundant.errors.OptionsError` unless ``robot`` is the arm this plan was made for.

        The same joints by name, and the same kinematics: its forward kinematics of the plan's ``q`` gives the
        tip positions the plan recorded (within 1e-6 m), which tells apart two arms whose joints share names.
        """
        names = list(getattr(robot, "joint_names", []))
        expected = f"the arm of the plan, joints {self.joint_names}"
        if names != list(self.joint_names):
            raise OptionsError("robot", getattr(robot, "name", robot), expected)
        if self.q.size and self.positions.shape == (self.q.shape[0], 2):
            off = float(np.max(np.linalg.norm(robot.fk(self.q) - self.positions, axis=1)))
            if not off <= 1e-6:
                raise OptionsError(
                    "robot", getattr(robot, "name", robot),
                    f"{expected} (its tip is {off:.3g} m from where the plan's joints put the plan's arm's)",
                )

    def export_trajectory(
        self,
        filename: str | os.PathLike[str],
        rate: float = 100.0,
        *,
        ros: int = 2,
        approach: bool = False,
        robot: Any = None,
    ) -> pathlib.Path:
        """Write the motion sampled at ``rate`` [1/s] for a controller, atomically; the format follows the extension.

        ``.csv``: a header ``t,<joint>,...,<joint>_vel,...,<joint>_acc,...`` then one row per
        sample (t [s], q, qd, qdd). ``.json``: the layout of ROS's
        ``trajectory_msgs/JointTrajectory``: ``header``, ``joint_names`` and ``points``, each with
        ``positions``, ``velocities``, ``accelerations``, ``effort`` and ``time_from_start``: ROS 2's
        ``builtin_interfaces/Duration`` (``sec``, ``nanosec``) by default, ROS 1's (``secs``,
        ``nsecs``) with ``ros=1``. The samples are :meth:`sample`'s values at their times, and include
        the last instant of the motion.

        ``approach``: first the move from ``q_init`` (where the robot stands) to the first via point,
        rest to rest within the plan's velocity and acceleration limits
        (:mod:`planar_redundant.motion.approach`); the plan's motion then starts when it ends.

        ``robot`` (the arm the plan was made for, with inertias): the feed-forward torques
        ``pin.rnea(q, qd, qdd)`` [N m or N] fill the JSON's ``effort`` and the CSV's
        ``<joint>_tau`` columns (:func:`planar_redundant.model.dynamics.inverse_dynamics`).

        Raises:
            OptionsError: A bad rate, more than :data:`MAX_EXPORT_SAMPLES` samples, ``ros`` other than
                1 or 2, an extension other than .csv / .json, or an approach with no limit to bound it.
        """
        if not isinstance(filename, (str, os.PathLike)):
            raise OptionsError("filename", filename, "a path ending in .csv or .json")
        target = pathlib.Path(filename)
        if target.suffix.lower() not in (".csv", ".json"):
            raise OptionsError(
                "filename", str(target), "a path ending in .csv or .json (the format follows the extension)"
            )
        if ros not in (1, 2) or isinstance(ros, bool):
            raise OptionsError("ros", ros, "1 (secs / nsecs) or 2 (sec / nanosec, the default)")
        t, q, qd, qdd = self.export_samples(rate, approach=approach)
        tau = None
        if robot is not None:
            from planar_redundant.model.dynamics import inverse_dynamics

            self.check_arm(robot)
            tau = inverse_dynamics(robot, q, qd, qdd)
        if target.suffix.lower() == ".csv":
            text = trajectory_csv(self.joint_names, t, q, qd, qdd, tau)
        else:
            text = joint_trajectory_json(self.joint_names, t, q, qd, qdd, ros=ros, tau=tau)
        return atomic_write_text(target, text)

    def export_samples(
        self, rate: float = 100.0, *, approach: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(t, q, qd, qdd)`` of :meth:`export_trajectory`: (m,) [s] and three (m, n_joints) arrays."""
        rate = real("rate", rate, low=0.0, low_open=True, finite=True, expected="a sampling rate > 0 [1/s]")
        lead = 0.0
        if approach:
            from planar_redundant.motion.approach import approach_duration

            n = len(self.joint_names)
            v = np.asarray(self.limits.get("retime_velocity", self.limits.get("velocity", [np.inf] * n)), dtype=float)
            a = np.asarray(self.limits.get("retime_acceleration", [np.inf] * n), dtype=float)
            j = np.asarray(self.limits.get("retime_jerk", [np.inf] * n), dtype=float)
            lead = approach_duration(self.q_init, self.trajectory.q[0], v, a, np.zeros(n, dtype=bool), jerk=j)
        duration = self.duration + lead
        count = int(np.floor(duration * rate + 1e-9))
        if count + 2 > MAX_EXPORT_SAMPLES:
            raise OptionsError(
                "rate",
                rate,
                f"a rate giving at most {MAX_EXPORT_SAMPLES:,} samples over the {duration:g} s motion "
                f"(<= {(MAX_EXPORT_SAMPLES - 2) / max(duration, 1e-300):.6g} /s); this one gives {count + 1:,}",
            )
        t = np.arange(count + 1) / float(rate)
        if t[-1] < duration - 1e-12:
            t = np.append(t, duration)
        t[-1] = min(t[-1], duration)
        if not approach or lead == 0.0:
            q, qd, qdd = self.sample(np.clip(t - lead, 0.0, self.duration))
            return t, q, qd, qdd
        from planar_redundant.motion.approach import approach_sample

        q, qd, qdd = (np.empty((t.size, len(self.joint_names))) for _ in range(3))
        first = t < lead
        zeros = np.zeros(len(self.joint_names), dtype=bool)
        q[first], qd[first], qdd[first] = approach_sample(self.q_init, self.trajectory.q[0], lead, t[first], zeros)
        q[~first], qd[~first], qdd[~first] = self.sample(np.clip(t[~first] - lead, 0.0, self.duration))
        return t, q, qd, qdd

    @property
    def errors(self) -> np.ndarray:
        """(n,) distance between reached and desired tip at each via point [m]."""
        return np.sqrt(np.sum((self.positions - self.path.points) ** 2, axis=1))

    @property
    def total_error(self) -> float:
        """E_e of eq. (9): the summed position error [m]."""
        return float(self.errors.sum())

    @property
    def wall_time(self) -> float:
        """Seconds over all stages."""
        return float(sum(s.wall_time for s in self.stages))

    @property
    def nfev(self) -> int:
        """Objective evaluations over all stages."""
        return int(sum(s.nfev for s in self.stages))

    def summary(self) -> str:
        t = self.terms
        flag = "ok" if self.success else f"FAILED ({self.message})"
        clear = "" if self.min_clearance is None else f"  clearance={self.min_clearance.distance:.4g} m"
        return (
            f"{self.method:<11} {self.formulation or '-':<11} E_e={t['E_e']:.3e} m  D_j={t['D_j']:.4f}  "
            f"F={t['F']:.4e}{clear}  {self.wall_time * 1e3:8.1f} ms  {flag}"
        )

    # -- JSON -----------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {key: value() if callable(value) else value for key, value in self._json_items().items()}

    def _json_items(self) -> dict[str, Any]:
        """:meth:`to_dict`, the entries that grow with the via points as functions that make them (for
        :meth:`save`, which makes and writes them one at a time)."""
        return {
            "format": FORMAT,
            "robot_name": self.robot_name,
            "joint_names": list(self.joint_names),
            "method": self.method,
            "formulation": self.formulation,
            "path": lambda: _encode(self.path.to_dict()),
            # Numbers as floats whatever type they were given in, so that loading
            # (which reads floats) gives back the same JSON.
            "q": lambda: _encode(np.asarray(self.q, dtype=float)),
            "positions": lambda: _encode(np.asarray(self.positions, dtype=float)),
            "q_init": _encode(np.asarray(self.q_init, dtype=float)),
            "terms": {str(k): _encode(float(v)) for k, v in self.terms.items()},
            "weights": [_encode(float(w)) for w in self.weights],
            "stages": [s.to_dict() for s in self.stages],
            "success": bool(self.success),
            "message": self.message,
            "seed": None if self.seed is None else int(self.seed),
            "interrupted": bool(self.interrupted),
            "tolerance": _encode(float(self.tolerance)),
            "motion": lambda: None if self.motion is None else _encode(self.motion.to_dict()),
            "inserted": lambda: None if self.inserted is None else [bool(v) for v in np.asarray(self.inserted)],
            "deviation": None if self.deviation is None else _encode(float(self.deviation)),
            "limits": _encode(self.limits),
            "obstacles": [_encode(o.to_dict()) for o in self.obstacles],
            "clearance": None if self.clearance is None else _encode(float(self.clearance)),
            "min_clearance": None if self.min_clearance is None else _encode(self.min_clearance.to_dict()),
            "link_radius": None if self.link_radius is None else _encode(float(self.link_radius)),
            "violations": [_encode(v) for v in self.violations],
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Plan:
        if not isinstance(d, dict) or d.get("format") not in READABLE_FORMATS:
            given = d.get("format") if isinstance(d, dict) else None
            raise PlanarRedundantError(f"not a plan file: format={given!r}, expected one of {list(READABLE_FORMATS)}")
        try:
            return cls(
                robot_name=d["robot_name"],
                joint_names=list(d["joint_names"]),
                method=d["method"],
                formulation=d["formulation"],
                path=Path.from_dict(_decode(d["path"])),  # InvalidPathError is ours already
                q=np.asarray(_decode(d["q"]), dtype=float),
                positions=np.asarray(_decode(d["positions"]), dtype=float),
                q_init=np.asarray(_decode(d["q_init"]), dtype=float),
                terms={k: float(v) for k, v in _decode(d["terms"]).items()},
                weights=tuple(float(w) for w in _decode(d["weights"])),  # type: ignore[arg-type]
                stages=[Stage.from_dict(s) for s in d["stages"]],
                success=bool(d["success"]),
                message=d["message"],
                seed=None if d["seed"] is None else int(d["seed"]),
                interrupted=bool(d["interrupted"]),
                tolerance=float(_decode(d["tolerance"])),
                motion=None if d.get("motion") is None else Motion.from_dict(_decode(d["motion"])),
                inserted=None if d.get("inserted") is None else np.asarray(d["inserted"], dtype=bool),
                deviation=None if d.get("deviation") is None else float(_decode(d["deviation"])),
                limits=_decode(d.get("limits", {})),
                obstacles=tuple(obstacle_from_dict(_decode(o)) for o in d.get("obstacles", [])),
                clearance=None if d.get("clearance") is None else float(_decode(d["clearance"])),
                min_clearance=None
                if d.get("min_clearance") is None
                else Contact.from_dict(_decode(d["min_clearance"])),
                link_radius=None if d.get("link_radius") is None else float(_decode(d["link_radius"])),
                violations=[_decode(v) for v in d.get("violations", [])],
            )
        except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
            raise PlanarRedundantError(f"malformed plan file: {type(exc).__name__}: {exc}") from None

    def to_json(self, *, compact: bool = False) -> str:
        """The plan as JSON text: indented one space per level, or ``compact`` (no whitespace; the same values)."""
        if compact:  # json's C encoder (it has no indentation): about 10x faster on long plans
            return json.dumps(self.to_dict(), separators=(",", ":"), allow_nan=False)
        return json.dumps(self.to_dict(), indent=1, allow_nan=False)

    def save(self, filename: str | os.PathLike[str]) -> pathlib.Path:
        """Write the plan as JSON, atomically (see :func:`planar_redundant._io.atomic_write_bytes`). Returns the path written.

        Plans of more than :data:`COMPACT_ABOVE` via points are written compact (``to_json(compact=True)``:
        one line, a third of the size, written about 10x faster); shorter ones indented, to be read.
        """
        if not isinstance(filename, (str, os.PathLike)):
            raise PlanarRedundantError(f"filename={filename!r}: expected a path (str or os.PathLike)")
        if self.q.shape[0] > COMPACT_ABOVE:
            # The same bytes as to_json(compact=True), written value by value (memory: planar_redundant._io).
            return atomic_write_chunks(filename, compact_json_chunks(self._json_items()))
        return atomic_write_text(filename, self.to_json())

    @classmethod
    def load(cls, filename: str | os.PathLike[str]) -> Plan:
        """Read a plan written by :meth:`save`."""
        if not isinstance(filename, (str, os.PathLike)):
            raise PlanarRedundantError(f"filename={filename!r}: expected a path (str or os.PathLike)")
        path = pathlib.Path(filename)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise PlanarRedundantError(f"{path}: plan file not found") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
            raise PlanarRedundantError(f"{path}: not a readable plan JSON file ({exc})") from None
        return cls.from_dict(data)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Plan):
            return NotImplemented
        return self.to_json() == other.to_json()

    __hash__ = None  # type: ignore[assignment]


def _numeric(value: Any) -> bool:
    try:
        np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return True
