"""A mutation check: deliberate faults in the functions that enforce the guarantees, each of which the
tests must notice (kill). Run ``python tests/mutants.py`` (or ``tests/test_mutants.py`` under ``make test``).

Each mutant runs in its own pytest process with this module loaded as a plugin (``-p mutants``) and
``PLANAR_REDUNDANT_MUTANT=<name>``: the fault is applied by monkeypatching at start-up, in that process
only; nothing in the tree is edited. Only the tests relevant to the fault run (stopping at the first
failure), to stay fast. A mutant is killed when pytest exits 1 (a test failed); it survives on exit 0.

The faults (from issue 23):

* ``halved-distance``: ``Path.distance_to_segment`` returns half the distance (the tip may stray twice the bound);
* ``clearance-5mm``: ``Scene.distances`` reports every pair 5 mm farther apart than it is;
* ``retime-5pc``: the retimer is given limits 5 % looser than asked;
* ``ga-no-crossover``: the GA makes no child by crossover (mutation only);
* ``fk-link-1mm``: the fast FK has a last link 1 mm longer than the URDF's.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ENV = "PLANAR_REDUNDANT_MUTANT"


def _halved_distance() -> None:
    from planar_redundant.paths import Path as PathType

    original = PathType.distance_to_segment
    PathType.distance_to_segment = lambda self, segment, p: 0.5 * original(self, segment, p)


def _clearance_5mm() -> None:
    from planar_redundant.obstacles import Scene

    original = Scene.distances
    Scene.distances = lambda self, q: original(self, q) + 0.005


def _retime_5pc() -> None:
    from planar_redundant.motion import timing

    original = timing.retime_motion

    def looser(motion, velocity, acceleration, joint_names, **kwargs):
        scale = lambda x: None if x is None else 1.05 * np.asarray(x, dtype=float)  # noqa: E731
        return original(motion, scale(velocity), scale(acceleration), joint_names, **kwargs)

    timing.retime_motion = looser


def _ga_no_crossover() -> None:
    from planar_redundant.optim import ga_options

    cls = ga_options.GAOptions
    original = cls.__post_init__

    def no_crossover(self) -> None:
        original(self)
        object.__setattr__(self, "crossover_fraction", 0.0)

    cls.__post_init__ = no_crossover


def _fk_link_1mm() -> None:
    from planar_redundant.model.robot import PlanarRobot

    original = PlanarRobot.fk_unchecked

    def longer(self, q: np.ndarray) -> np.ndarray:
        # The last link's direction is exp(i Phi_n) for arms whose links lie along x at q = 0 (the paper's).
        phi = np.sum(np.asarray(q, dtype=float) * self.axis_signs, axis=-1)
        return original(self, q) + 1e-3 * np.stack([np.cos(phi), np.sin(phi)], axis=-1)

    PlanarRobot.fk_unchecked = longer


#: name -> (fault, the pytest arguments of the tests that must kill it)
MUTANTS: dict[str, tuple[Callable[[], None], list[str]]] = {
    "halved-distance": (_halved_distance, ["tests/test_oracles.py", "-k", "deviation_bound"]),
    "clearance-5mm": (_clearance_5mm, ["tests/test_oracles.py", "-k", "posed_geometry or self_distances"]),
    "retime-5pc": (_retime_5pc, ["tests/test_oracles.py", "-k", "retime_keeps or never_faster"]),
    "ga-no-crossover": (_ga_no_crossover, ["tests/test_optim_ga.py", "tests/test_optim_crossover.py"]),
    "fk-link-1mm": (_fk_link_1mm, ["tests/test_robot.py"]),
}


def pytest_configure(config) -> None:
    """Apply the mutant named by PLANAR_REDUNDANT_MUTANT in this pytest process."""
    name = os.environ.get(ENV)
    if name:
        MUTANTS[name][0]()


def run(name: str, timeout: float = 600.0) -> tuple[bool, str]:
    """``(killed, summary)``: the mutant's relevant tests in a fresh pytest process."""
    _, args = MUTANTS[name]
    env = {**os.environ, ENV: name, "PYTHONPATH": os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])}
    env.pop("PLANAR_REDUNDANT_CI", None)  # the mutant run's own skips are not the point
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "mutants", "-x", "-q", "-p", "no:cacheprovider", "-m", "", "-rf", *args],
        cwd=HERE.parent, env=env, capture_output=True, text=True, timeout=timeout,
    )
    lines = proc.stdout.strip().splitlines()
    failed = [line.split(" - ")[0].removeprefix("FAILED ") for line in lines if line.startswith("FAILED ")]
    summary = (lines[-1] if lines else proc.stderr.strip()[-300:]) + (f" ({', '.join(failed)})" if failed else "")
    if proc.returncode not in (0, 1):
        raise RuntimeError(f"mutant {name}: pytest exited {proc.returncode}: {summary}\n{proc.stderr[-2000:]}")
    return proc.returncode == 1, summary


def main() -> int:
    survived = []
    for name in MUTANTS:
        killed, summary = run(name)
        print(f"{name:18s} {'killed' if killed else 'SURVIVED'}: {summary}")
        if not killed:
            survived.append(name)
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
