"""The mutation check (tests/mutants.py) under ``make test``: every deliberate fault is killed by the tests."""

from __future__ import annotations

import mutants
import pytest


@pytest.mark.slow
@pytest.mark.parametrize("name", list(mutants.MUTANTS))
def test_the_suite_kills_the_mutant(name: str) -> None:
    killed, summary = mutants.run(name)
    assert killed, f"mutant {name} survived its tests: {summary}"
