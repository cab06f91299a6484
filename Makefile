# The two commands of the README: `make demo` and `make test`.
#
# PYTHON picks the interpreter (`make test PYTHON=python3.13`); each one gets its own virtual
# environment: .venv for the default python3, .venv-X.Y when PYTHON is given (VENV overrides).
# It is installed with the exact versions CI tested on that Python, constraints/pyX.Y.txt, when
# there is one; `make test-latest` tries the newest releases pyproject.toml allows instead.
PYTHON ?= python3
PYVER := $(shell $(PYTHON) -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null)
ifeq ($(origin PYTHON),file)
VENV ?= .venv
else
VENV ?= .venv-$(PYVER)
endif
PY := $(VENV)/bin/python
CONSTRAINTS ?= $(wildcard constraints/py$(PYVER).txt)
PIP := $(PY) -m pip install --quiet $(if $(CONSTRAINTS),--constraint $(CONSTRAINTS))
LATEST_VENV := $(VENV)-latest
DEMO_SCENARIO ?= diagrams/zmp_walking.yaml
DEMO_OUTPUT ?=
DEMO_VISUALIZE ?= meshcat

.PHONY: demo test install lint bench models clean python test-latest constraints reproduce

# Creates $(1) with PYTHON unless it exists with the same Python version.
define make_venv
	@test -n "$(PYVER)" || { echo "error: PYTHON=$(PYTHON) does not run; give an interpreter,\
	 e.g. make test PYTHON=/path/to/python3.13" >&2; exit 1; }
	@if test -x $(1)/bin/python; then \
	  have=$$($(1)/bin/python -c 'import sys; print("%d.%d" % sys.version_info[:2])'); \
	  test "$$have" = "$(PYVER)" || { echo "error: $(1) has Python $$have, PYTHON=$(PYTHON) is\
	 $(PYVER): remove $(1) or pick another VENV" >&2; exit 1; }; \
	else $(PYTHON) -m venv $(1); fi
endef

$(VENV)/.installed: pyproject.toml $(CONSTRAINTS)
	$(call make_venv,$(VENV))
	@test -n "$(CONSTRAINTS)" || echo "note: no constraints/py$(PYVER).txt (CI tests Python\
	 $(patsubst constraints/py%.txt,%,$(wildcard constraints/py*.txt))): installing the newest\
	 releases pyproject.toml allows" >&2
	$(PIP) --upgrade pip
	$(PIP) -e .
	touch $@

$(VENV)/.test-installed: $(VENV)/.installed
	$(PIP) -e '.[test,sweep]'
	touch $@

install: $(VENV)/.installed

# The path of the environment's python, for the README's other commands:
# `$(make -s python PYTHON=python3.13) apps/bench.py`.
python: $(VENV)/.installed
	@echo $(PY)

# The main demo, headless: Meshcat serves on localhost while it runs (URL printed) and the
# run's record, with the static Meshcat recording, lands in results/ (or DEMO_OUTPUT).
demo: $(VENV)/.installed
	$(PY) apps/simulate.py --scenario $(DEMO_SCENARIO) --visualize $(DEMO_VISUALIZE) \
	    $(if $(DEMO_OUTPUT),--output $(DEMO_OUTPUT))

test: $(VENV)/.test-installed
	$(PY) -m pytest

# The newest releases pyproject.toml allows (what a plain `pip install -e .` gets today), in
# their own environment $(VENV)-latest; `make constraints` then records them as tested.
test-latest:
	$(call make_venv,$(LATEST_VENV))
	$(LATEST_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(LATEST_VENV)/bin/python -m pip install --quiet --upgrade --upgrade-strategy eager -e '.[test,sweep]'
	$(LATEST_VENV)/bin/python -m pytest

# Writes constraints/pyX.Y.txt from $(VENV)-latest (after `make test-latest` passed; CI then
# tests it on that Python: .ci/run runs every constraints file).
constraints:
	test -x $(LATEST_VENV)/bin/python
	mkdir -p constraints
	{ echo "# The versions CI tests on Python $(PYVER) (.ci/run); written by" \
	    "\`make test-latest constraints PYTHON=python$(PYVER)\`."; \
	  $(LATEST_VENV)/bin/python -m pip freeze --all --exclude-editable \
	    | grep -v -E '^(setuptools|wheel)=='; } > constraints/py$(PYVER).txt

lint: $(VENV)/.test-installed
	$(PY) -m ruff check drake_biped apps tests
	$(PY) -m ruff format --check drake_biped apps tests

bench: $(VENV)/.installed
	$(PY) apps/bench.py

# Every figure and table of the chapter next to the chapter's numbers (several walks: minutes),
# into results/reproduction/ with reproduction.md; REPRODUCE_ARGS e.g. "--quick" or "--only
# push_compare" (apps/reproduce.py --help).
reproduce: $(VENV)/.installed
	$(PY) apps/reproduce.py $(REPRODUCE_ARGS)

# Rewrites models/*.urdf from the parameter tables in drake_biped/model_params.py.
models: $(VENV)/.installed
	$(PY) -m drake_biped.model_params

clean:
	rm -rf results .pytest_cache
