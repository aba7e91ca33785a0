"""The studio's arm, described as data so that the server and its planning worker load the same one."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from planar_redundant.model.robot import PlanarRobot, default_urdf_path

__all__ = ["load_robot", "robot_spec"]


def robot_spec(
    urdf: str | Path | None = None,
    robot: str | None = None,
    tip: str | None = None,
    tip_offset: Any = None,
    package_dirs: Any = (),
) -> dict[str, Any]:
    """A JSON-able description of the arm: a URDF file or an example-robot-data name, the tip and packages.

    With neither ``urdf`` nor ``robot``: the shipped 0.4 / 0.3 / 0.3 m arm (tip ``tool0``).
    """
    return {
        "urdf": None if urdf is None else str(Path(urdf).resolve()),
        "robot": robot,
        "tip": tip,
        "tip_offset": None if tip_offset is None else [float(v) for v in tip_offset],
        "package_dirs": [str(Path(d).resolve()) for d in package_dirs or ()],
    }


def load_robot(spec: dict[str, Any]) -> PlanarRobot:
    """The :class:`PlanarRobot` of a :func:`robot_spec`."""
    if spec.get("robot") is not None:
        return PlanarRobot.from_example_robot_data(
            spec["robot"],
            tip=spec.get("tip"),
            tip_offset=spec.get("tip_offset"),
            package_dirs=spec.get("package_dirs") or [],
        )
    urdf = spec.get("urdf")
    if urdf is None and spec.get("tip") is None and spec.get("tip_offset") is None and not spec.get("package_dirs"):
        return PlanarRobot.default()
    return PlanarRobot.from_urdf(
        default_urdf_path() if urdf is None else urdf,
        tip=spec.get("tip") or ("tool0" if urdf is None else None),
        package_dirs=spec.get("package_dirs") or [],
        tip_offset=spec.get("tip_offset"),
    )
