"""The progress bar: what one line says, and that it stays silent off a terminal or when disabled."""

from __future__ import annotations

import io

import numpy as np

from planar_redundant.progress import ProgressBar, format_progress


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_sequential_progress_names_point_generation_bar_and_best() -> None:
    """Sequential GA: via point (1-based), generation of max, a half-full bar for half the work, best F."""
    line = format_progress({"stage": "ga", "point": 9, "of_points": 20, "generation": 100, "best": 0.0123}, generations=200)
    assert "point 10/20" in line and "gen 100/200" in line and "best F 1.230e-02" in line
    assert "[" + "#" * 10 + "-" * 10 + "]" in line  # (9 + 100/200) / 20 of the work done


def test_trajectory_progress_shows_the_summed_error() -> None:
    """Trajectory GA: generation of ``of`` and E_e [m]."""
    line = format_progress({"stage": "ga", "generation": 50, "of": 200, "best": 1.5, "E_e": 0.25})
    assert "gen  50/200" in line and "E_e 2.50e-01 m" in line and "point" not in line


def test_gps_progress_has_no_bar() -> None:
    """Pattern search: iterations and E_e, no generation bar."""
    line = format_progress({"stage": "gps", "E_e": 1e-15, "iterations": 120})
    assert line.startswith("gps") and "120 iterations" in line and "[" not in line


def test_bar_is_silent_when_the_stream_is_not_a_terminal() -> None:
    """A pipe or file (StringIO has isatty() False) gets nothing."""
    stream = io.StringIO()
    with ProgressBar(stream) as bar:
        bar({"stage": "ga", "generation": 1, "of": 10, "best": 1.0})
    assert stream.getvalue() == ""


def test_bar_is_silent_when_disabled_even_on_a_terminal() -> None:
    """--quiet: enabled=False wins over a terminal."""
    stream = FakeTerminal()
    with ProgressBar(stream, enabled=False) as bar:
        bar({"stage": "ga", "generation": 1, "of": 10, "best": 1.0})
    assert stream.getvalue() == ""


def test_bar_redraws_in_place_throttled_and_erases_itself() -> None:
    """On a terminal: carriage returns, at most one redraw per period within a stage, a stage change always drawn, erased at the end."""
    stream = FakeTerminal()
    bar = ProgressBar(stream, rate=1e-6)  # one redraw per ~11 days: only the first and stage changes
    for g in range(1, 50):
        bar({"stage": "ga", "generation": g, "of": 50, "best": 1.0 / g})
    bar({"stage": "gps", "E_e": 1e-15, "iterations": 3})
    drawn = stream.getvalue()
    assert drawn.count("\r") == 2 and "gen   1/50" in drawn and "gps" in drawn
    bar.close()
    assert stream.getvalue().endswith("\r") and stream.getvalue()[len(drawn):].strip() == ""


def test_bar_settings_are_checked() -> None:
    """enabled is a boolean or None, generations an integer >= 1 or None, rate a number > 0 [1/s]."""
    import pytest

    from planar_redundant.errors import OptionsError

    for kwargs, match in (({"enabled": 1}, r"enabled=1: expected True or False or None"),
                          ({"generations": 0}, r"generations=0: expected an integer >= 1 or None"),
                          ({"rate": 0.0}, r"rate=0\.0: expected a number > 0 \[1/s\]"),
                          ({"rate": "fast"}, r"rate='fast'")):
        with pytest.raises(OptionsError, match=match):
            ProgressBar(io.StringIO(), **kwargs)
    assert ProgressBar(io.StringIO(), enabled=np.bool_(True), generations=np.int64(5)).enabled is True


def test_a_forced_bar_off_a_terminal_writes_whole_lines_at_stage_changes_and_once_a_second() -> None:
    """ProgressBar(enabled=True) into a pipe or a log (the CLI's --progress): newline-ended lines, no
    carriage returns; every stage change at once, the rest at most one a second; close() erases nothing."""
    import io

    from planar_redundant.progress import ProgressBar

    stream = io.StringIO()
    bar = ProgressBar(stream, enabled=True, rate=1000.0)
    assert bar.lines
    bar({"stage": "ga", "generation": 1, "of": 10, "best": 1.0})
    bar({"stage": "ga", "generation": 2, "of": 10, "best": 0.5})  # within the second: dropped
    bar({"stage": "gps", "E_e": 1e-15, "iterations": 3})  # a new stage: written
    bar.close()
    lines = stream.getvalue().split("\n")
    assert "\r" not in stream.getvalue() and lines[-1] == ""
    assert [line.split()[0] for line in lines[:-1]] == ["ga", "gps"]
    assert "gen   1/10" in lines[0] and "3 iterations" in lines[1]
