# Two set-up commands: `make demo` and `make test`. Both create .venv when missing.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
OUT    ?= out/demo

.PHONY: all demo test lint docs lab bench exercises clean

all: test

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test,qi,fast]'
	@touch $(STAMP)

demo: $(STAMP)
	QI_LOG_LEVEL=error MPLBACKEND=Agg $(VENV)/bin/nao-teach demo --out $(OUT)

test: $(STAMP) docs
	$(VENV)/bin/ruff check .
	QI_LOG_LEVEL=error MPLBACKEND=Agg $(PY) -m pytest

# The API reference from the docstrings (pdoc; any warning is an error) into build/docs.
docs: $(STAMP)
	$(PY) docs/build_api.py build/docs

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

# JupyterLab on notebooks/; the venv's bin comes first on PATH, so a terminal opened in the lab
# finds `nao-teach` (the notebooks' grading cells say `nao-teach grade -e exNN`).
# `NAO_TEACH_FAST=1 make lab` runs the notebooks' short versions.
lab: $(STAMP)
	PATH="$(abspath $(VENV))/bin:$$PATH" QI_LOG_LEVEL=error $(VENV)/bin/jupyter lab notebooks/

bench: $(STAMP)
	QI_LOG_LEVEL=error MPLBACKEND=Agg $(VENV)/bin/nao-teach bench

exercises: $(STAMP)
	$(PY) tools/make_exercises.py

clean:
	rm -rf out .pytest_cache build *.egg-info
