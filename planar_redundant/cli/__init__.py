"""The ``planar-redundant`` command line: ``main`` (the sub-commands) and ``io`` (staged, atomic outputs, signals)."""

from __future__ import annotations

from planar_redundant.cli.commands import main

__all__ = ["main"]
