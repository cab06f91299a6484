# The two commands of the README: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
DEMO_SCENARIO ?= diagrams/zmp_walking.yaml

.PHONY: demo test install lint bench models clean

$(VENV)/.installed: pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e .
	touch $@

$(VENV)/.test-installed: $(VENV)/.installed
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

install: $(VENV)/.installed

# The main demo, headless: Meshcat serves on localhost while it runs (URL printed) and the
# run's record, with the static Meshcat recording, lands in results/.
demo: $(VENV)/.installed
	$(PY) apps/simulate.py --scenario $(DEMO_SCENARIO) --visualize meshcat

test: $(VENV)/.test-installed
	$(PY) -m pytest

lint: $(VENV)/.test-installed
	$(PY) -m ruff check drake_biped apps tests
	$(PY) -m ruff format --check drake_biped apps tests

bench: $(VENV)/.installed
	$(PY) apps/bench.py

# Rewrites models/*.urdf from the parameter tables in drake_biped/model_params.py.
models: $(VENV)/.installed
	$(PY) -m drake_biped.model_params

clean:
	rm -rf results .pytest_cache
