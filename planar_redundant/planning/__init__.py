"""The planner: :func:`~planar_redundant.plan` and its stages.

``planner`` (``plan()``, methods and formulations), ``request`` (one validated request), ``defaults``
(the planner's default weights and options), ``stages`` / ``compiled`` (GA + pattern search, Python and
compiled), ``gps``, ``pinv``, ``branches``, ``smooth``, ``avoid``, ``roadmap*`` (the global search among
obstacles), ``finish`` (deviation, clearance, timing and limits after the search), ``contract`` (the one
check of success), ``fitness`` (the paper's objective), ``result`` (:class:`~planar_redundant.Plan`).
"""
