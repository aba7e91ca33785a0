"""Options of generalized pattern search (GPS), MATLAB's names in Python spelling.

Defaults are those of MATLAB's ``patternsearch`` (about R2015). Fields whose
MATLAB default depends on the number of variables ``n`` default to ``None``
("MATLAB's rule for this n"), resolved by :meth:`PatternSearchOptions.resolve`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from planar_redundant.errors import OptionsError
from planar_redundant.optim._checks import check_bool, check_choice, check_int, check_real

PollMethod = Literal["2N", "N+1"]
PollingOrder = Literal["consecutive", "success", "random"]
SearchMethod = Literal["latin_hypercube", "ga", None]


@dataclass(frozen=True)
class PatternSearchOptions:
    """Settings of :func:`~planar_redundant.optim.pattern_search`; validated on construction.

    Attributes:
        poll_method: Positive basis, ``"2N"`` (+-e_i, MATLAB default) or ``"N+1"``
            (e_i and -(1, ..., 1)).
        complete_poll: Evaluate every poll point and move to the best one
            (``True``), or stop at the first improving one (``False``, default).
        polling_order: ``"consecutive"`` (fixed order), ``"success"`` (the last
            successful direction first, move-to-front) or ``"random"``.
        initial_mesh_size: Mesh size at the start, > 0.
        expansion_factor: Mesh multiplier after a successful iteration, >= 1.
        contraction_factor: Mesh multiplier after an unsuccessful one, in (0, 1).
        max_mesh_size: Upper limit of the mesh size, > 0 (may be inf).
        scale_mesh: Scale each coordinate's step by a power of two (MATLAB ScaleMesh).
        mesh_tolerance: Stop when the mesh size falls below this (exit flag 1), > 0.
        step_tolerance: Stop after a move shorter than this when the mesh size is
            also below it (exit flag 2), > 0.
        function_tolerance: Stop after a move that decreased f by less than this
            when the mesh size is below ``step_tolerance`` (exit flag 3), > 0.
        max_iterations: Iteration limit (exit flag 0). ``None``: ``100 * n``.
        max_function_evaluations: Evaluation limit (exit flag 0). ``None``: ``2000 * n``.
        search: Optional search step before the poll: ``None`` (MATLAB default),
            ``"latin_hypercube"`` or ``"ga"``.
        complete_search: Evaluate every search point and take the best (``True``),
            or stop at the first improving one.
        search_points: Search points per iteration (Latin hypercube points, or the
            GA population). ``None``: ``15 * n`` (MATLAB's Latin hypercube level 15).
        search_iterations: Number of first iterations that run the search step
            (MATLAB's ``iterlim``, default 1).
        search_generations: Generations of the GA search (ours; MATLAB's searchga
            runs a full default ga).

    Raises:
        OptionsError: For any value outside its range, naming it.
    """

    poll_method: PollMethod = "2N"
    complete_poll: bool = False
    polling_order: PollingOrder = "consecutive"
    initial_mesh_size: float = 1.0
    expansion_factor: float = 2.0
    contraction_factor: float = 0.5
    max_mesh_size: float = math.inf
    scale_mesh: bool = True
    mesh_tolerance: float = 1e-6
    step_tolerance: float = 1e-6
    function_tolerance: float = 1e-6
    max_iterations: int | None = None
    max_function_evaluations: int | None = None
    search: SearchMethod = None
    complete_search: bool = False
    search_points: int | None = None
    search_iterations: int = 1
    search_generations: int = 10

    def __post_init__(self) -> None:
        put = object.__setattr__  # normalise fields of the frozen instance
        check_choice("poll_method", self.poll_method, ("2N", "N+1"))
        put(self, "complete_poll", check_bool("complete_poll", self.complete_poll))
        check_choice("polling_order", self.polling_order, ("consecutive", "success", "random"))
        initial = check_real("initial_mesh_size", self.initial_mesh_size, low=0.0, low_open=True, finite=True)
        put(self, "initial_mesh_size", initial)
        put(self, "expansion_factor", check_real("expansion_factor", self.expansion_factor, low=1.0, finite=True))
        contraction = check_real(
            "contraction_factor", self.contraction_factor, low=0.0, high=1.0, low_open=True, high_open=True
        )
        put(self, "contraction_factor", contraction)
        put(self, "max_mesh_size", check_real("max_mesh_size", self.max_mesh_size, low=0.0, low_open=True))
        if self.initial_mesh_size > self.max_mesh_size:
            raise OptionsError("initial_mesh_size", self.initial_mesh_size, f"<= max_mesh_size={self.max_mesh_size:g}")
        put(self, "scale_mesh", check_bool("scale_mesh", self.scale_mesh))
        for name in ("mesh_tolerance", "step_tolerance", "function_tolerance"):
            put(self, name, check_real(name, getattr(self, name), low=0.0, low_open=True))
        put(self, "max_iterations", check_int("max_iterations", self.max_iterations, 1, allow_none=True))
        put(
            self,
            "max_function_evaluations",
            check_int("max_function_evaluations", self.max_function_evaluations, 1, allow_none=True),
        )
        check_choice("search", self.search, (None, "latin_hypercube", "ga"))
        put(self, "complete_search", check_bool("complete_search", self.complete_search))
        put(self, "search_points", check_int("search_points", self.search_points, 2, allow_none=True))
        put(self, "search_iterations", check_int("search_iterations", self.search_iterations, 1))
        put(self, "search_generations", check_int("search_generations", self.search_generations, 1))

    def resolve(self, n: int) -> tuple[int, int, int]:
        """``(max_iterations, max_function_evaluations, search_points)`` for ``n`` variables."""
        max_iterations = self.max_iterations if self.max_iterations is not None else 100 * n
        max_evaluations = self.max_function_evaluations if self.max_function_evaluations is not None else 2000 * n
        search_points = self.search_points if self.search_points is not None else 15 * n
        return max_iterations, max_evaluations, search_points
