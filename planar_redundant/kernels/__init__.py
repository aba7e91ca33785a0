"""Numba kernels: forward kinematics (``fk``), arm-obstacle distances (``obstacles``), the roadmap (``roadmap``),
resolved-rate tracking (``pinv``).

Leaves of the package: they import numpy and numba only, nothing above them, so each can be compiled
(and cached) alone. Long for numba's sake: a kernel is one compiled function, its steps marked inside.
"""
