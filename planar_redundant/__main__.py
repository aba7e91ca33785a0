"""``python -m planar_redundant``: the ``planar-redundant`` command line."""

from planar_redundant.cli import run

run()
