"""``planar-redundant plan``: one path for any planar URDF (plan.json, run.json, trajectories, figures, playback.html).

The flags in groups (robot, path, method, GA, pattern search, motion, obstacles, output), their translation into
:func:`planar_redundant.plan`'s arguments (and a studio scene's, ``--scene``), the run and what it prints.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
from collections.abc import Iterator, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

import planar_redundant as pr
from planar_redundant._io import atomic_write_text
from planar_redundant._validate import is_integer
from planar_redundant.cli.arguments import (
    EPILOG,
    _add_robot_flags,
    _at_least,
    _deviation,
    _fraction,
    _grid_step,
    _nonnegative,
    _obstacle_flags,
    _output_flags,
    _positive,
    _positive_limit,
    _real,
    _torque_limit,
    _via_points,
)
from planar_redundant.cli.common import (
    _CSV_LINES,
    EXIT_NOT_SUCCESS,
    EXIT_OK,
    PROG,
    RUN_FILE,
    CommandLineError,
    _bar_enabled,
    _check_out,
    _interrupted_after_search,
    _load_robot,
    _measured_on,
    _obstacles,
    _one_line,
    _progress,
    _save_interrupted,
    _staged_output,
    cli_words,
    path_from_csv,
)
from planar_redundant.cli.io import deferred_signals, remove_outputs, say
from planar_redundant.errors import OptionsError
from planar_redundant.planning.planner import DEFAULT_GA_OPTIONS as GA
from planar_redundant.planning.planner import DEFAULT_PS_OPTIONS as PS
from planar_redundant.progress import ProgressBar

#: What ``plan`` writes first and keeps together, also when interrupted during the figures or the HTML.
PLAN_FILES = ("plan.json", RUN_FILE, "trajectory.csv", "trajectory.json")

#: Everything ``plan`` writes into --out: a run replaces these as a whole (those it does not write, e.g. with
#: --no-figures, are removed), so that --out never shows the figures or the playback of another plan.
PLAN_OUTPUTS = (*PLAN_FILES, "figures/", "playback.html")


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """``plan``: one path for any planar URDF (its flags in groups: path, robot, method, motion, obstacles, outputs)."""
    pl = sub.add_parser(
        "plan",
        help="plan one path for any planar URDF: plan.json, figures, playback.html",
        description="Plan the joints along a path. '--path line' and '--path circle' without numbers are the paper's "
        "paths, weights and start configuration; any number given replaces the paper's.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _robot_and_path_flags(pl)
    _method_flags(pl)
    _search_flags(pl)
    _motion_flags(pl)
    among = pl.add_argument_group("obstacles (plane coordinates [m], like the path)")
    _obstacle_flags(among)
    among.add_argument(
        "--roadmap-resolution",
        type=_grid_step,
        metavar="DEG",
        help="grid step [deg] of the global search among obstacles (3R arms: the last link's angle; others: the "
        "cell within which samples merge); default 2.5, finer finds narrower passages",
    )
    out = pl.add_argument_group("output")
    out.add_argument(
        "--out",
        required=True,
        type=Path,
        metavar="DIR",
        help="output directory: plan.json, run.json, trajectory.csv, trajectory.json, figures/, playback.html",
    )
    out.add_argument("--quiet", action="store_true", help="no progress bar")
    out.add_argument(
        "--progress",
        action="store_true",
        help="progress on stderr even when it is not a terminal (whole lines, at most one a second)",
    )
    _output_flags(out)
    return pl


def _robot_and_path_flags(pl: argparse.ArgumentParser) -> None:
    """plan's robot and path groups: --urdf / --robot ..., --path / --scene and the numbers of a line or circle."""
    robot = pl.add_argument_group("robot")
    source = robot.add_mutually_exclusive_group()
    source.add_argument(
        "--urdf", type=Path, metavar="FILE", help="planar arm URDF (default: the shipped 0.4/0.3/0.3 m 3R arm)"
    )
    _add_robot_flags(robot, source)
    path = pl.add_argument_group("path")
    path.add_argument(
        "--path",
        metavar="line|circle|FILE.csv",
        help="the paper's line or circle, or a CSV of x,y via points [m] (this or --scene is required)",
    )
    path.add_argument(
        "--scene",
        type=Path,
        metavar="FILE.json",
        help="a studio scene (path, obstacles, options; saved by `planar-redundant studio`) instead of --path: its "
        "options are used, and the method flags given here replace them",
    )
    path.add_argument("--start", nargs=2, type=_real, metavar=("X", "Y"), help="line start [m] (paper: 0.8 0.4)")
    path.add_argument("--end", nargs=2, type=_real, metavar=("X", "Y"), help="line end [m] (paper: 0.1 0.9)")
    path.add_argument("--center", nargs=2, type=_real, metavar=("X", "Y"), help="circle centre [m] (paper: -0.05 0.76)")
    path.add_argument("--radius", type=_positive, metavar="R", help="circle radius [m] (paper: 0.15)")
    path.add_argument(
        "--points", type=_via_points, metavar="N", help="number of via points for line / circle (paper: 20)"
    )
    path.add_argument(
        "--duration", type=_positive, default=5.0, metavar="S", help="time along the path [s] (default 5)"
    )


def _method_flags(pl: argparse.ArgumentParser) -> None:
    """plan's method group: --method, --formulation, --seed, --weights, --q-init, --tolerance."""
    method = pl.add_argument_group("method")
    method.add_argument(
        "--method",
        choices=pr.METHODS,
        default="gps+smooth",
        help="default gps+smooth: the paper's GA + pattern search, then the least-motion solution branch (no joint flips) "
        "and least joint motion; gps: the paper's method as it defines it",
    )
    method.add_argument(
        "--formulation",
        choices=pr.FORMULATIONS,
        default="sequential",
        help="GA stage: one GA per via point or one GA on the whole path",
    )
    method.add_argument(
        "--seed", type=_at_least(0), default=0, help="seed of the GA and restarts, an integer >= 0 (default 0)"
    )
    method.add_argument(
        "--weights",
        nargs=4,
        type=_real,
        metavar=("C1", "C2", "C3", "C4"),
        help="weights of eq. (8), summing to 1 (paper: line 0.4 0.1 0.3 0.2, circle 0.7 0.1 0.1 0.1)",
    )
    method.add_argument(
        "--q-init",
        nargs="+",
        type=_real,
        metavar="Q",
        help="configuration before the first via point, one value per joint, in degrees for revolute joints "
        "and m for sliders (plan.json stores it in rad) (paper: 60 -30 -30 deg)",
    )
    method.add_argument(
        "--tolerance",
        type=_positive,
        default=1e-9,
        metavar="M",
        help="largest per-via-point error [m] for success (default 1e-9)",
    )


def _search_flags(pl: argparse.ArgumentParser) -> None:
    """plan's genetic algorithm and pattern search groups (defaults: Table 1, the planner's)."""
    gao = pl.add_argument_group("genetic algorithm (defaults: Table 1 of the paper)")
    gao.add_argument("--population", type=_at_least(1), metavar="N", help=f"population size ({GA.population_size})")
    gao.add_argument("--generations", type=_at_least(1), metavar="N", help=f"generations ({GA.max_generations})")
    gao.add_argument(
        "--elite-count",
        type=_at_least(0),
        metavar="N",
        help=f"elite individuals, below --population ({GA.elite_count})",
    )
    gao.add_argument(
        "--crossover-fraction",
        type=_fraction,
        metavar="F",
        help=f"crossover fraction in [0, 1] ({GA.crossover_fraction}; the paper's 'crossover rate 1.2' cannot be a fraction)",
    )
    gao.add_argument(
        "--stall-generations",
        type=_at_least(1),
        metavar="N",
        help=f"stop after N generations without improvement ({GA.max_stall_generations})",
    )
    pso = pl.add_argument_group("pattern search")
    pso.add_argument("--poll-method", choices=("2N", "N+1"), help=f"poll basis ({PS.poll_method})")
    pso.add_argument(
        "--complete-poll",
        action=argparse.BooleanOptionalAction,
        default=None,
        help=f"evaluate the whole poll (default: {PS.complete_poll}, as in the paper)",
    )
    pso.add_argument(
        "--mesh-tolerance",
        type=_positive,
        metavar="T",
        help=f"stop when the mesh size is below T [rad or m] ({PS.mesh_tolerance:g})",
    )
    pso.add_argument(
        "--function-tolerance",
        type=_positive,
        metavar="T",
        help=f"stop when the error decreases by less than T [m] ({PS.function_tolerance:g})",
    )
    pso.add_argument(
        "--max-iterations",
        type=_at_least(1),
        metavar="N",
        help="pattern search iteration limit per via point (default: max(2000, 1000 x joints))",
    )


def _motion_flags(pl: argparse.ArgumentParser) -> None:
    """plan's motion group: --deviation, the joint limits, --keep-timing; the trajectory files' --rate, --ros, --approach."""
    mot = pl.add_argument_group("motion (between via points, limits, timing)")
    mot.add_argument(
        "--deviation",
        type=_deviation,
        default="auto",
        metavar="M|auto|none",
        help="largest distance of the tip from the path between via points [m], kept by inserting via points; "
        "auto (default): 1 mm, best effort; none: the via points as given",
    )
    mot.add_argument(
        "--max-velocity",
        nargs="+",
        type=_nonnegative,
        metavar="V",
        help="retime to the fastest motion under these joint velocity limits [rad/s; m/s for sliders], one value or one per "
        "joint (default with --max-acceleration: the URDF's <limit velocity>)",
    )
    mot.add_argument(
        "--max-acceleration",
        nargs="+",
        type=_nonnegative,
        metavar="A",
        help="joint acceleration limits for the retiming [rad/s^2; m/s^2 for sliders], one value or one per joint",
    )
    mot.add_argument(
        "--max-torque",
        nargs="+",
        type=_torque_limit,
        metavar="T|urdf",
        help="joint torque limits for the retiming [N m; N for sliders], one value or one per joint, or urdf "
        "(the URDF's <limit effort>); needs the URDF's <inertial> elements, gravity along world -z",
    )
    mot.add_argument(
        "--max-jerk",
        nargs="+",
        type=_positive_limit,
        metavar="J",
        help="joint jerk limits [rad/s^3; m/s^3 for sliders], one value or one per joint: an acceleration-continuous "
        "motion (C2 joint path, smoothed timing law), retimed under the other limits (default: the URDF's "
        "<limit velocity>)",
    )
    mot.add_argument(
        "--keep-timing",
        action="store_true",
        help="keep the path's times exactly; by default the motion is slowed where it would break the URDF's velocity "
        "limits (a plan that breaks them with --keep-timing is not a success: exit 3)",
    )
    mot.add_argument(
        "--rate",
        type=_positive,
        default=100.0,
        metavar="HZ",
        help="sampling rate of trajectory.csv / trajectory.json [1/s] (default 100; at most 1,000,000 samples)",
    )
    mot.add_argument(
        "--ros",
        type=int,
        choices=(1, 2),
        default=2,
        help="trajectory.json's time layout: 2 (default) ROS 2's sec / nanosec, 1 ROS 1's secs / nsecs",
    )
    mot.add_argument(
        "--approach",
        action="store_true",
        help="trajectory files start with the move from --q-init (where the robot stands) to the first via point, "
        "rest to rest within the limits",
    )



def run(args: argparse.Namespace) -> int:
    # The figures render in a background process started before the search, so that matplotlib's
    # import runs on an idle core while this one searches, and the figures render while this
    # process writes the plan, the trajectories and the HTML (planar_redundant.viz.background;
    # in this process when no core is idle, or PLANAR_REDUNDANT_BACKGROUND=0).
    # It is ended on any way out of this block (an error, Ctrl-C) and waited for when the files are wanted.
    with contextlib.ExitStack() as outputs:
        return _plan_with(args, outputs)


def _start_outputs(args: argparse.Namespace, outputs: contextlib.ExitStack) -> dict[str, Any]:
    """The figures' and the HTML's output processes (as asked), started before the search."""
    if not args.figures:
        return {}
    from planar_redundant.viz.background import OutputProcess, worthwhile

    # In this process after the search when no core is idle (the overlap would only add a process's imports).
    # The HTML renders in this process while the figures render in theirs: a third process on two cores
    # was slower (3.2 s against 2.5 s for the line's default outputs), the HTML costing 0.2-0.4 s.
    return {"figures": outputs.enter_context(OutputProcess("figures", background=worthwhile()))}


@contextlib.contextmanager
def _ending(background: dict[str, Any]) -> Iterator[None]:
    try:
        yield
    finally:
        for process in background.values():
            process.close()


def _plan_with(args: argparse.Namespace, outputs: contextlib.ExitStack) -> int:
    _check_out(args.out)
    robot = _load_robot(
        args.urdf, args.tip, robot=args.robot, tip_offset=args.tip_offset, package_dirs=args.package_dir, warn=True
    )
    path, default_weights = _build_path(args, robot)
    options = _plan_options(args, robot, path, default_weights)
    ga_options = options["ga_options"]  # the progress bar counts the flags' generations, also with --scene
    if args.scene is not None:
        options = _scene_options(args, robot, options)
    background = _start_outputs(args, outputs)  # after the input is checked: bad input starts no process
    say(
        f"planning {path.name} ({path.n} via points, {path.duration:g} s) for {robot.name} "
        f"({robot.n_joints} joints, tip {robot.tip}) with {options.get('method', 'gps+smooth')}, seed {options.get('seed')}"
    )
    with ProgressBar(enabled=_bar_enabled(args), generations=ga_options.max_generations) as bar:
        try:
            with _flag_names():
                result = pr.plan(robot, path, progress=_progress(bar), **options)
        except pr.PlanInterrupted as stop:
            bar.close()
            code = _save_interrupted(stop.plan, args.out / "plan.json", "plan")
            _write_run(args.out / RUN_FILE, args, robot)
            with deferred_signals():  # the previous run's trajectories and figures are another plan's
                remove_outputs(args.out, [o for o in PLAN_OUTPUTS if o not in ("plan.json", RUN_FILE)])
            return code
        except pr.CollisionError as exc:
            if exc.plan is None:  # refused before any search (a via point inside an obstacle...): exit 2
                raise
            # No collision-free motion found: the best plan, colliding, is written as a plan that is not a success.
            bar.close()
            collision, result = exc, exc.plan
        else:
            collision = None
    _warn_low_rate(args.rate, result)
    written = (
        ["plan.json", RUN_FILE, "trajectory.csv", "trajectory.json"]
        + (["figures/"] if args.figures else [])
        + (["playback.html"] if args.html else [])
    )
    kept: list[str] = []
    try:
        # Results on disk before anything is printed about them; the plan first, so that
        # Ctrl-C during the figures or the HTML keeps it.
        # (The background processes are ended before the staging directory is kept or removed.)
        with (
            _staged_output(args.out, keep_on_interrupt=PLAN_FILES, kept=kept, owned=PLAN_OUTPUTS) as tmp,
            _ending(background),
        ):
            # PNG figures only (SVG doubles the rendering time; pr.plots.paper_figures(...).save(dir) writes both).
            targets = {"figures": tmp / "figures", "html": tmp / "playback.html"}
            for kind, process in background.items():
                process.submit(robot, result, targets[kind])
            with deferred_signals():  # the plan, its run record and its trajectory are kept together or not at all
                result.save(tmp / "plan.json")
                _write_run(tmp / RUN_FILE, args, robot)
                # The motion for a controller: t, q, qd, qdd per joint (CSV) and ROS's JointTrajectory layout (JSON).
                # Feed-forward torques (effort, _tau columns) when the URDF gives the arm its inertias.
                arm = robot if _has_mass(robot) else None
                with _flag_names():
                    result.export_trajectory(tmp / "trajectory.csv", rate=args.rate, approach=args.approach, robot=arm)
                    result.export_trajectory(
                        tmp / "trajectory.json", rate=args.rate, ros=args.ros, approach=args.approach, robot=arm
                    )
            if args.html:
                pr.viz.export_html(robot, result, tmp / "playback.html")
            for process in background.values():
                process.wait()
    except KeyboardInterrupt:
        return _interrupted_after_search("plan", args.out, kept, "the finished plan")
    return _report(args, result, written, collision)


def _plan_options(
    args: argparse.Namespace, robot: pr.PlanarRobot, path: pr.Path, default_weights: pr.Weights
) -> dict[str, Any]:
    """:func:`planar_redundant.plan`'s keyword arguments from plan's flags (checked in this order), before --scene's."""
    weights = args.weights if args.weights is not None else default_weights
    shipped = args.urdf is None and args.robot is None and args.tip_offset is None
    q_init = _q_init(robot, args.q_init) if args.q_init is not None else (pr.paper.Q_INIT if shipped else None)
    ga_options, ps_options = _options(args)
    obstacles = _obstacles(args, robot)
    _check_rate(args.rate, path.duration)
    return {
        "method": args.method,
        "formulation": args.formulation,
        "weights": weights,
        "q_init": q_init,
        "seed": args.seed,
        "ga_options": ga_options,
        "ps_options": ps_options,
        "tolerance": args.tolerance,
        "deviation": args.deviation,
        "velocity": _limits(args.max_velocity, robot, "--max-velocity"),
        "acceleration": _limits(args.max_acceleration, robot, "--max-acceleration"),
        "obstacles": obstacles,
        "clearance": args.clearance,
        "link_radius": args.link_radius,
        "torque": _torque_limits(args.max_torque, robot),
        "jerk": _limits(args.max_jerk, robot, "--max-jerk"),
        "roadmap": None
        if getattr(args, "roadmap_resolution", None) is None
        else pr.roadmap.RoadmapOptions(resolution=float(np.deg2rad(args.roadmap_resolution))),
        "keep_timing": args.keep_timing,
    }


def _report(args: argparse.Namespace, result: pr.Plan, written: list[str], collision: pr.CollisionError | None) -> int:
    """What plan prints once its files are written (the plan, its stages, clearance, contract), and its exit status."""
    say(result.summary())
    for stage in result.stages:
        say(_stage_line(stage))
    if result.min_clearance is not None:
        say(_clearance_line(result))
    say(_contract_line(result))
    say(f"wrote {args.out}/: {', '.join(written)}")
    if collision is not None:
        say(
            f"{PROG} plan: error: {_one_line(cli_words(str(collision)))} (the best plan found, colliding, is written; "
            f"exit status {EXIT_NOT_SUCCESS})",
            err=True,
        )
        return EXIT_NOT_SUCCESS
    if not result.success:
        reason = cli_words(result.message)
        say(f"note: not a success (exit status {EXIT_NOT_SUCCESS}): {reason}")
        say(f"{PROG} plan: not a success: {_one_line(reason)}", err=True)
        return EXIT_NOT_SUCCESS
    return EXIT_OK


def _check_rate(rate: float, duration: float) -> None:
    """--rate refused before planning when the path's own duration already gives too many samples."""
    from planar_redundant.planning.result import MAX_EXPORT_SAMPLES

    if duration * rate + 2 > MAX_EXPORT_SAMPLES:
        raise CommandLineError(
            f"--rate {rate:g}: the {duration:g} s path would give {int(duration * rate) + 1:,} samples in each "
            f"trajectory file, above {MAX_EXPORT_SAMPLES:,}; expected --rate <= {(MAX_EXPORT_SAMPLES - 2) / duration:.6g}"
        )


def _warn_low_rate(rate: float, plan: pr.Plan) -> None:
    """A warning when samples every 1 / rate seconds step over whole stretches between via points."""
    gaps = np.diff(plan.times)
    gaps = gaps[gaps > 0]
    if gaps.size and rate * float(gaps.min()) < 2.0:
        say(
            f"{PROG} plan: warning: --rate {rate:g} samples every {1e3 / rate:.3g} ms, but the motion passes via points "
            f"{float(gaps.min()) * 1e3:.3g} ms apart: the trajectory files may not show the motion between them "
            f"(raise --rate to {2.0 / float(gaps.min()):.3g} or more)",
            err=True,
        )


def _contract_line(plan: pr.Plan) -> str:
    """What was checked on the finished motion (planar_redundant.planning.contract), as measured."""
    from planar_redundant.planning import contract

    if plan.violations:
        kinds = ", ".join(dict.fromkeys(v["kind"] for v in plan.violations))
        return f"checked on the finished motion: broken ({kinds}); see the note"
    parts = [
        f"{int(np.sum(~plan.inserted)) if plan.inserted is not None else plan.path.n} via points within "
        f"{plan.tolerance:g} m"
    ]
    if plan.deviation is not None:
        parts.append(f"deviation {plan.deviation:.3e} m")
    n = len(plan.joint_names)
    v = np.asarray(plan.limits.get("retime_velocity", plan.limits.get("velocity", [np.inf] * n)), dtype=float)
    if np.any(np.isfinite(v)):
        peak = contract.peak_rates(plan.trajectory)[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = float(np.max(np.where(np.isfinite(v), peak / v, 0.0)))
        parts.append(f"joint speeds up to {ratio:.3f} of their limits")
    if plan.inserted is not None:
        worst = float(plan.errors[plan.inserted].max())
        parts.append(f"{int(plan.inserted.sum())} via point(s) inserted, on the path within {worst:.1e} m")
    return "checked on the finished motion: ok (" + ", ".join(parts) + ")"


def _clearance_line(plan: pr.Plan) -> str:
    """The closest approach along the motion: distance [m], link, obstacle (or other link), time and segment."""
    contact = plan.min_clearance
    if contact is None or not math.isfinite(contact.distance):
        return "min clearance: nothing to check (no obstacle, no pair of non-adjacent links)"
    asked = f"; asked for {plan.clearance:g} m" if plan.clearance is not None else ""
    return f"min clearance: {contact.describe()}{asked}"


#: What the optimizers' exit flags mean, in the command line's words (see pr.optim.GA_EXIT_FLAGS).
GA_FLAG_WORDS = {
    1: "converged (best score no longer changing)",
    3: "stalled for --stall-generations",
    5: "reached the fitness limit",
    0: "ran all --generations",
    -1: "stopped early",
    -5: "ran out of time",
}


#: See pr.optim.PATTERN_SEARCH_EXIT_FLAGS.
PS_FLAG_WORDS = {
    1: "mesh below --mesh-tolerance",
    2: "step below the step tolerance",
    3: "error change below --function-tolerance",
    0: "hit --max-iterations",
}


def _limits(values: list[float] | None, robot: pr.PlanarRobot, flag: str) -> float | list[float] | None:
    """One limit for every joint, or one per joint, as typed."""
    if values is None:
        return None
    if len(values) == 1:
        return values[0]
    if len(values) != robot.n_joints:
        raise CommandLineError(
            f"{flag}: expected one value or {robot.n_joints} (one per joint: {', '.join(robot.joint_names)}), got {len(values)}"
        )
    return values


def _torque_limits(values: list[float | str] | None, robot: pr.PlanarRobot) -> float | str | list[float] | None:
    """--max-torque: ``"urdf"``, one limit, or one per joint."""
    if values is not None and "urdf" in values:
        if len(values) != 1:
            raise CommandLineError("--max-torque: expected urdf alone, or numbers")
        return "urdf"
    return _limits(values, robot, "--max-torque")  # type: ignore[arg-type]


def _has_mass(robot: pr.PlanarRobot) -> bool:
    return sum(robot.model.inertias[j].mass for j in range(1, robot.model.njoints)) > 0.0


def _flag_counts(flags: Sequence[int], words: dict[int, str]) -> str:
    counts: dict[int, int] = {}
    for f in flags:
        counts[int(f)] = counts.get(int(f), 0) + 1
    return ", ".join(f"{n} {words.get(f, f'exit flag {f}')}" for f, n in sorted(counts.items(), key=lambda kv: -kv[1]))


def _stage_line(stage: pr.Stage) -> str:
    """One line per stage: evaluations, time and why it stopped, in words (not exit flags)."""
    info = stage.info or {}
    reason = stage.exit_reason
    if stage.exit_reason.startswith("interrupted"):
        return f"  {stage.method:<8} {stage.nfev:>9} evaluations  {stage.wall_time:8.3f} s  {reason}"
    if stage.method == "ga" and "exit_flags" in info:
        flags = list(info["exit_flags"])
        reason = f"one GA per via point ({len(flags)}): {_flag_counts(flags, GA_FLAG_WORDS)}"
    elif stage.method == "ga" and "exit_flag" in info:
        reason = f"one GA on the whole path: {_flag_counts([info['exit_flag']], GA_FLAG_WORDS)}"
    elif stage.method == "gps" and "exit_flags" in info:
        flags = list(np.ravel(info["exit_flags"]))
        rounds = int(info.get("restart_rounds", 0))
        reason = f"one search per via point ({len(flags)}): {_flag_counts(flags, PS_FLAG_WORDS)}"
        reason += f"; {rounds} restart round{'s' if rounds != 1 else ''} for via points off target" if rounds else ""
    return f"  {stage.method:<8} {stage.nfev:>9} evaluations  {stage.wall_time:8.3f} s  {reason}"


#: Library parameter -> the option a user of the command line typed.
FLAGS = {
    "population_size": "--population",
    "max_generations": "--generations",
    "elite_count": "--elite-count",
    "crossover_fraction": "--crossover-fraction",
    "max_stall_generations": "--stall-generations",
    "poll_method": "--poll-method",
    "complete_poll": "--complete-poll",
    "mesh_tolerance": "--mesh-tolerance",
    "function_tolerance": "--function-tolerance",
    "max_iterations": "--max-iterations",
    "seed": "--seed",
    "weights": "--weights",
    "tolerance": "--tolerance",
    "deviation": "--deviation",
    "velocity": "--max-velocity",
    "acceleration": "--max-acceleration",
    "torque": "--max-torque",
    "jerk": "--max-jerk",
    "clearance": "--clearance",
    "link_radius": "--link-radius",
    "rate": "--rate",
    "ros": "--ros",
    "approach": "--approach",
}


@contextlib.contextmanager
def _flag_names() -> Iterator[None]:
    """Re-raise an OptionsError about a parameter the user set by a flag in that flag's name."""
    try:
        yield
    except OptionsError as exc:
        flag = FLAGS.get(exc.name)
        if flag is None:
            raise
        expected = exc.expected
        for name, other in FLAGS.items():
            expected = expected.replace(name, other)
        value = (
            " ".join(f"{v:g}" for v in exc.value)
            if isinstance(exc.value, (list, tuple)) and all(isinstance(v, (int, float)) for v in exc.value)
            else f"{exc.value}"
        )
        raise CommandLineError(f"{flag} {value}: expected {expected}") from None


def _scene_options(args: argparse.Namespace, robot: pr.PlanarRobot, flags: dict[str, Any]) -> dict[str, Any]:
    """``plan --scene``: the scene's options and obstacles, replaced by the flags given (those not at their default).

    The scene's obstacles come first, then those of --obstacles / --obstacle.
    """
    from planar_redundant.studio.scene import read_scene

    scene = read_scene(args.scene)
    options = scene.plan_arguments(robot)
    plan_parser = add_parser(argparse.ArgumentParser(prog=PROG).add_subparsers())
    default = plan_parser.get_default
    given = {
        "method": args.method != default("method"),
        "formulation": args.formulation != default("formulation"),
        "weights": args.weights is not None,
        "q_init": args.q_init is not None,
        "seed": args.seed != default("seed"),
        "tolerance": args.tolerance != default("tolerance"),
        "deviation": args.deviation != default("deviation"),
        "velocity": args.max_velocity is not None,
        "acceleration": args.max_acceleration is not None,
        "clearance": args.clearance is not None,
        "link_radius": args.link_radius is not None,
        "keep_timing": bool(args.keep_timing),
        "torque": args.max_torque is not None,
        "jerk": args.max_jerk is not None,
        "roadmap": getattr(args, "roadmap_resolution", None) is not None,
    }
    for name, is_given in given.items():
        if is_given:
            options[name] = flags[name]
    ga_flags = ("population", "generations", "elite_count", "crossover_fraction", "stall_generations")
    ps_flags = ("poll_method", "complete_poll", "mesh_tolerance", "function_tolerance", "max_iterations")
    if any(getattr(args, f) is not None for f in ga_flags):
        options["ga_options"] = flags["ga_options"]
    if any(getattr(args, f) is not None for f in ps_flags):
        options["ps_options"] = flags["ps_options"]
    extra = tuple(flags["obstacles"] or ())
    if extra:
        options["obstacles"] = pr.obstacles.as_obstacles([*options.get("obstacles", ()), *extra])
    return options


def _build_path(args: argparse.Namespace, robot: pr.PlanarRobot | None = None) -> tuple[pr.Path, pr.Weights]:
    """The path of ``--path`` (or ``--scene``) and the paper's weights for it (the line's for a CSV or a scene)."""
    if (args.path is None) == (getattr(args, "scene", None) is None):
        raise CommandLineError(
            "--path and --scene: expected exactly one of them (the paper's line or circle, a CSV of via points, or a studio scene)"
        )
    given = {flag for flag in ("start", "end", "center", "radius", "points") if getattr(args, flag) is not None}
    if args.path is None:
        if given:
            raise CommandLineError(
                f"--{sorted(given)[0]} does not apply to --scene (the scene's path is planned as saved)"
            )
        from planar_redundant.studio.scene import read_scene

        return read_scene(args.scene).path, pr.paper.LINE_WEIGHTS
    allowed = {"line": {"start", "end", "points"}, "circle": {"center", "radius", "points"}}.get(args.path, set())
    extra = sorted(given - allowed)
    if extra:
        kind = args.path if args.path in ("line", "circle") else "a CSV path"
        raise CommandLineError(
            f"--{extra[0]} does not apply to {kind} (line: --start --end --points; circle: --center --radius --points)"
        )
    if args.path == "line":
        paper = pr.paper.line_path().meta
        path = pr.paths.line(
            args.start or paper["start"],
            args.end or paper["end"],
            n=args.points or 20,
            duration=args.duration,
            name="line",
        )
        return path, pr.paper.LINE_WEIGHTS
    if args.path == "circle":
        paper = pr.paper.circle_path().meta
        radius = args.radius if args.radius is not None else paper["radius"]
        path = pr.paths.circle(
            args.center or paper["center"], radius, n=args.points or 20, duration=args.duration, name="circle"
        )
        return path, pr.paper.CIRCLE_WEIGHTS
    numbers: list[int] = []
    path = path_from_csv(args.path, robot, args.duration, line_numbers=numbers)
    _CSV_LINES.append((Path(args.path).name, numbers))
    return path, pr.paper.LINE_WEIGHTS


def _q_init(robot: pr.PlanarRobot, values: list[float]) -> np.ndarray:
    """``--q-init`` [deg for revolute joints, m for sliders] -> joints [rad, m], checked against the limits in the user's units."""
    rotary = np.array([t != "prismatic" for t in robot.joint_types])
    units = ", ".join(f"{n} [{'deg' if r else 'm'}]" for n, r in zip(robot.joint_names, rotary, strict=True))
    if len(values) != robot.n_joints:
        raise CommandLineError(
            f"--q-init: expected {robot.n_joints} values, one per joint ({units}), got {len(values)}"
        )
    q = np.where(rotary, np.deg2rad(values), np.asarray(values, dtype=float))
    outside = np.flatnonzero((q < robot.lower - 1e-12) | (q > robot.upper + 1e-12))
    if outside.size:
        k = int(outside[0])
        lo, hi = np.rad2deg([robot.lower[k], robot.upper[k]]) if rotary[k] else (robot.lower[k], robot.upper[k])
        unit = "deg" if rotary[k] else "m"
        raise CommandLineError(
            f"--q-init: {robot.joint_names[k]} = {values[k]:g} {unit} is outside its limits [{lo:.6g}, {hi:.6g}] {unit}"
        )
    return q


def _options(args: argparse.Namespace) -> tuple[pr.optim.GAOptions, pr.optim.PatternSearchOptions]:
    """Table 1 / the planner's pattern search defaults with the flags given replaced (validated again)."""
    ga_flags = {
        "population": "population_size",
        "generations": "max_generations",
        "elite_count": "elite_count",
        "crossover_fraction": "crossover_fraction",
        "stall_generations": "max_stall_generations",
    }
    ps_flags = {
        "poll_method": "poll_method",
        "complete_poll": "complete_poll",
        "mesh_tolerance": "mesh_tolerance",
        "function_tolerance": "function_tolerance",
        "max_iterations": "max_iterations",
    }
    ga = {field: getattr(args, flag) for flag, field in ga_flags.items() if getattr(args, flag) is not None}
    ps = {field: getattr(args, flag) for flag, field in ps_flags.items() if getattr(args, flag) is not None}
    population = ga.get("population_size", GA.population_size)
    elite = ga.get("elite_count", GA.elite_count)
    if is_integer(population) and is_integer(elite) and elite >= population:
        given = "" if args.elite_count is not None else f" (the default; pass --elite-count below {population})"
        raise CommandLineError(
            f"--elite-count {elite}{given} must be below --population {population}, so that children are made"
        )
    with _flag_names():
        return replace(GA, **ga), replace(PS, **ps)


def _write_run(filename: Path, args: argparse.Namespace, robot: pr.PlanarRobot) -> None:
    """run.json: how the plan was made, and which URDF and tip ``show`` should load."""
    urdf = None if args.urdf is None else str(Path(args.urdf).resolve())
    dirs = [str(Path(d).resolve()) for d in args.package_dir or ()]
    record = {
        "format": "planar_redundant.run/1",
        "command": [PROG, *sys.argv[1:]],
        "urdf": urdf,
        "robot": args.robot,
        "tip": robot.tip,
        "tip_offset": robot.tip_offset.tolist(),
        "package_dirs": dirs,
        "version": pr.__version__,
        **_measured_on(),
    }
    atomic_write_text(filename, json.dumps(record, indent=1) + "\n")
