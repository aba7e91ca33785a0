"""The motion between via points, usable without a planner.

``motion`` (:class:`~planar_redundant.Motion`: the joint path and its timing), ``interpolate`` (the joint
path through the via points), ``timing`` (time-optimal retiming of a motion under velocity, acceleration
and torque limits), ``deviation`` (the tip's distance from the Cartesian path between via points),
``slow_down`` (the default slow-down where URDF velocity limits are broken), ``approach`` (a rest-to-rest
move to the first via point), ``physics`` (execution in MuJoCo; imported on first use).
"""

from __future__ import annotations

from planar_redundant.motion.motion import Motion, monotone_slopes

__all__ = ["Motion", "monotone_slopes"]
