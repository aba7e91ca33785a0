# Two commands do all the set-up on a fresh machine (see README):
#   make reproduce   the paper on the shipped arm: table, figures, playback HTML in results/
#   make test        the whole test suite (installs Chromium for the browser test if missing)
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup reproduce test browser lint bench clean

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

test: setup browser
	$(BIN)/python -m pytest

lint: setup
	$(BIN)/ruff check planar_redundant tests benchmarks

bench: setup
	$(BIN)/python benchmarks/bench_planner.py

clean:
	rm -rf $(VENV) results build *.egg-info
