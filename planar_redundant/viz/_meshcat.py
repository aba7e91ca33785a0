"""meshcat and pyzmq, imported once for the viz package.

meshcat 0.3.2 imports ``zmq.eventloop.ioloop``, deprecated since pyzmq 17; the
warning is about meshcat's code, not ours or the user's, so it is silenced here.
"""

from __future__ import annotations

import warnings

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import meshcat.animation
    import meshcat.geometry as mg
    import zmq

__all__ = ["meshcat", "mg", "zmq"]
