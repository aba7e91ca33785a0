"""Exceptions raised by planar_redundant.

Every error a user can cause derives from :class:`PlanarRedundantError`. Each
subclass keeps the offending value on the instance and formats its message from
it, so that a message always names what was given and what was expected.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "CollisionError",
    "InvalidPathError",
    "NotPlanarError",
    "OptionsError",
    "OutputError",
    "PlanarRedundantError",
    "PlanarRedundantWarning",
    "URDFError",
    "UnreachableError",
]


class PlanarRedundantError(Exception):
    """Root of every error raised by planar_redundant on bad input."""


class PlanarRedundantWarning(UserWarning):
    """Root of the warnings of planar_redundant: the input is used, but part of it is probably not what was
    meant (a link without ``<inertial>`` among links with mass, obstacle geometry the arm's plane does not cut).
    The command line prints each on one line of stderr."""


class OptionsError(PlanarRedundantError, ValueError):
    """An option, argument or parameter has a value outside its allowed range.

    Attributes:
        name: Name of the parameter.
        value: The value that was given.
        expected: What would have been accepted.
    """

    def __init__(self, name: str, value: Any, expected: str) -> None:
        self.name = name
        self.value = value
        self.expected = expected
        super().__init__(f"{name}={_short(value)}: expected {expected}")


class URDFError(PlanarRedundantError, ValueError):
    """A URDF cannot be used: missing file, malformed XML, no movable joint..."""

    def __init__(self, message: str, source: str | None = None) -> None:
        self.source = source
        super().__init__(f"{source}: {message}" if source else message)


class NotPlanarError(PlanarRedundantError, ValueError):
    """The kinematic chain does not keep its tip in one plane.

    Attributes:
        joint: Name of the joint that breaks planarity.
        axis: Its axis in world coordinates, shape (3,).
    """

    def __init__(self, joint: str, axis: Any, reason: str) -> None:
        self.joint = joint
        self.axis = axis
        super().__init__(f"joint {joint!r} with world axis {_short(axis)}: {reason}")


class UnreachableError(PlanarRedundantError, ValueError):
    """Via points lie outside what the arm can reach.

    Attributes:
        indices: Indices of the offending via points.
    """

    def __init__(self, message: str, indices: Any = ()) -> None:
        self.indices = tuple(int(i) for i in indices)
        super().__init__(message)


class CollisionError(PlanarRedundantError, ValueError):
    """No collision-free motion was found: a via point inside an obstacle, an obstacle over the base,
    or a passage too narrow for the arm at the clearance asked for.

    Attributes:
        indices: The via points concerned (for a stretch of motion, the via points at its ends).
        obstacle: The obstacle's name (or the other link's, for a self-collision).
        plan: The best plan found, colliding (``success`` False), or None when none was searched.
    """

    def __init__(self, message: str, indices: Any = (), obstacle: str = "", plan: Any = None) -> None:
        self.indices = tuple(int(i) for i in indices)
        self.obstacle = obstacle
        self.plan = plan
        super().__init__(message)


class InvalidPathError(PlanarRedundantError, ValueError):
    """A path is malformed: NaN or inf, wrong shape, too few points, bad duration."""


class OutputError(PlanarRedundantError, OSError):
    """A file could not be written (disk full, file too large, no such or no writable directory...).

    Also an :class:`OSError` (with the operating system's ``errno`` and ``strerror``), so that code catching
    ``OSError`` keeps working; its message names the file the caller asked for, never the temporary file an
    atomic write goes through: ``cannot write '/x/plan.json': No space left on device``.

    Attributes:
        filename: The file (or directory) that could not be written, as the caller named it.
        errno: The operating system's error number, or None.
        strerror: The operating system's reason (``"No space left on device"``).
    """

    def __init__(self, filename: Any, strerror: str, errno: int | None = None) -> None:
        super().__init__(errno, strerror)  # OSError(errno, strerror): sets .errno and .strerror
        self.filename = str(filename)

    @classmethod
    def from_os_error(cls, filename: Any, exc: OSError) -> OutputError:
        """The error of writing ``filename`` that failed with ``exc`` (its reason, not its file name)."""
        return cls(filename, exc.strerror or str(exc), exc.errno)

    def __str__(self) -> str:
        return f"cannot write {self.filename!r}: {self.strerror}"

    def __reduce__(self) -> tuple[Any, ...]:  # pickled across processes (a study's workers) by its own arguments
        return (type(self), (self.filename, self.strerror, self.errno))


def _short(value: Any) -> str:
    """repr of ``value`` rounded for messages, at most ~80 characters."""
    try:
        import numpy as np

        if isinstance(value, np.ndarray) or (
            isinstance(value, (list, tuple)) and value and all(isinstance(v, (int, float)) for v in value)
        ):
            # One line whatever the shape (array2string breaks rows of a 2-D array): a message is one line.
            text = " ".join(np.array2string(np.asarray(value, dtype=float), precision=4, separator=", ").split())
        else:
            text = repr(value)
    except Exception:  # pragma: no cover - repr of exotic objects
        text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
