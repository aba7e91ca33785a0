# Two commands do all the set-up on a fresh machine (see README):
#   make reproduce   the paper on the shipped arm: table, figures, playback HTML in results/
#   make test        the whole test suite (installs Chromium for the browser test if missing)
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup reproduce test browser lint bench readme-figures docs clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	$(BIN)/planar-redundant warm-up
	touch $(STAMP)

setup: $(STAMP)

reproduce: setup
	$(BIN)/planar-redundant reproduce --out results/

# Debian's chromium for the headless-browser playback test (root or sudo needed once).
browser:
	@if command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1; then :; \
	else \
		SUDO=$$( [ "$$(id -u)" = 0 ] && echo "" || echo sudo ); \
		$$SUDO apt-get update -qq && $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; \
	fi

# PLANAR_REDUNDANT_CI=1: a skipped test fails (tests/conftest.py): every dev dependency is installed here.
test: setup browser
	PLANAR_REDUNDANT_CI=1 $(BIN)/python -m pytest -n 2

lint: setup
	$(BIN)/ruff check planar_redundant tests benchmarks

bench: setup
	$(BIN)/python benchmarks/bench_planner.py

# README and docs/ figures from benchmarks/results/ (tests/test_readme_figures.py checks they agree).
readme-figures: setup
	$(BIN)/python benchmarks/readme_figures.py

# The documentation site into site/ (tests/test_docs.py builds it the same way); `mkdocs serve` to preview.
docs: setup
	$(BIN)/mkdocs build --strict

clean:
	rm -rf $(VENV) results build site *.egg-info
