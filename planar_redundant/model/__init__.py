"""The arm: URDF -> Pinocchio model -> :class:`~planar_redundant.PlanarRobot` (plane, chain, kinematics, dynamics).

``robot`` (the planar arm over a Pinocchio model), ``urdf`` (loading, generated arms), ``chain`` (the joint
chain to the tip), ``plane`` (the arm's plane and its coordinates), ``dynamics`` (inverse dynamics, effort
limits). Imports only the base modules and ``kernels``.
"""
