"""A one-line progress bar for long searches, fed by :func:`planar_redundant.plan`'s ``progress`` dicts.

The planner reports, per GA generation, ``{"stage": "ga", "generation", "best", ...}``
(with ``"point"`` / ``"of_points"`` in the sequential formulation, ``"of"`` and
``"E_e"`` in the trajectory formulation) and, after the pattern search,
``{"stage": "gps", "E_e", "iterations"}``. :class:`ProgressBar` turns them into a
line redrawn in place on a terminal::

    ga  point  7/20  gen 143/200  [#########-----------]  best F 1.203e-02  E_e 4.1e-03

It draws only when its stream is a terminal (so logs and pipes stay clean) and
at most ``rate`` times a second; ``enabled=False`` (the CLI's ``--quiet``)
silences it altogether. ``enabled=True`` on a stream that is not a terminal (the
CLI's ``--progress`` into a log or a pipe) writes whole lines instead, at every
stage change and at most once a second, so that a log shows where a long run is.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

from planar_redundant._validate import boolean, integer, real

__all__ = ["ProgressBar", "format_progress"]

_WIDTH = 20


def format_progress(info: dict[str, Any], generations: int | None = None) -> str:
    """One line describing a ``progress`` dict of the planner.

    Args:
        info: What the planner reported (see the module docstring).
        generations: Generations per GA run, used when ``info`` has no ``"of"``.

    Returns:
        The line, without a newline.
    """
    stage = str(info.get("stage", "?"))
    parts = [f"{stage:<3}"]
    fraction = None
    of = info.get("of", generations)
    generation = info.get("generation")
    if "point" in info and "of_points" in info:
        point, points = int(info["point"]), int(info["of_points"])
        parts.append(f"point {point + 1:>2}/{points}")
        if generation is not None and of:
            fraction = (point + min(int(generation), int(of)) / int(of)) / points
    elif generation is not None and of:
        fraction = min(int(generation), int(of)) / int(of)
    if generation is not None:
        parts.append(f"gen {int(generation):>3}" + (f"/{int(of)}" if of else ""))
    if "iterations" in info:
        parts.append(f"{int(info['iterations'])} iterations")
    if fraction is not None:
        filled = round(_WIDTH * fraction)
        parts.append("[" + "#" * filled + "-" * (_WIDTH - filled) + "]")
    if "best" in info:
        parts.append(f"best F {float(info['best']):.3e}")
    if "E_e" in info:
        parts.append(f"E_e {float(info['E_e']):.2e} m")
    return "  ".join(parts)


class ProgressBar:
    """Callable progress sink that redraws one line on a terminal.

    Args:
        stream: Where to draw; ``sys.stderr`` by default (stdout stays for results).
        enabled: Force on or off; by default on exactly when ``stream`` is a terminal.
        generations: GA generations per run, for the bar when the planner does not say.
        rate: Largest number of redraws per second [1/s].

    Use as a context manager, or call :meth:`close` to erase the line.

    Raises:
        OptionsError: ``enabled`` not a boolean or None, ``generations`` not an integer >= 1
            or None, ``rate`` not a number > 0.
    """

    def __init__(
        self,
        stream: TextIO | None = None,
        *,
        enabled: bool | None = None,
        generations: int | None = None,
        rate: float = 10.0,
    ) -> None:
        self.stream = sys.stderr if stream is None else stream
        enabled = boolean("enabled", enabled, allow_none=True)
        terminal = _is_terminal(self.stream)
        self.enabled = terminal if enabled is None else enabled
        #: Whole lines (a log or a pipe) rather than one line redrawn in place (a terminal).
        self.lines = not terminal
        self.generations = integer("generations", generations, 1, allow_none=True)
        self.label = ""
        self._period = 1.0 / real("rate", rate, low=0.0, low_open=True, unit="1/s")
        if self.lines:
            self._period = max(self._period, 1.0)
        self._last = -float("inf")
        self._stage = None
        self._drawn = 0

    def __call__(self, info: dict[str, Any]) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        stage = info.get("stage")
        # Always draw a stage change (the GPS report comes once); throttle the rest.
        if stage == self._stage and now - self._last < self._period:
            return
        self._stage, self._last = stage, now
        line = format_progress(info, self.generations)
        if self.label:
            line = f"{self.label}  {line}"
        self._write(line)

    def _write(self, line: str) -> None:
        if self.lines:
            self.stream.write(line + "\n")
            self.stream.flush()
            return
        # \r back to the start of the line, then blank out what is left of the previous one.
        pad = max(0, self._drawn - len(line))
        self.stream.write("\r" + line + " " * pad)
        self.stream.flush()
        self._drawn = len(line)

    def close(self) -> None:
        """Erase the bar, leaving the cursor at the start of an empty line."""
        if self.enabled and self._drawn and not self.lines:
            self.stream.write("\r" + " " * self._drawn + "\r")
            self.stream.flush()
        self._drawn = 0
        self._stage = None

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _is_terminal(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # closed or file-like without isatty
        return False
