# DSAC: `make paper` regenerates every figure into results/; `make test` runs the tests.
# Both create .venv and install the package with its test extras on first use.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.dsac-installed
CORES ?= 2
export PATH := $(abspath $(VENV))/bin:$(PATH)

.PHONY: all test test-fast test-nojit test-slurm paper lint bench clean udunits bytecode browser

all: test

$(STAMP): pyproject.toml
	@$(MAKE) --no-print-directory udunits
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check --upgrade pip
	$(PY) -m pip install -q --disable-pip-version-check -e '.[test]'
	@touch $@

## test: the whole suite, then the pure-Python (NUMBA_DISABLE_JIT=1) subset
test: $(STAMP) bytecode browser
	$(PY) -m pytest -m "not exhaustive"
	$(MAKE) --no-print-directory test-nojit

test-fast: $(STAMP) bytecode
	$(PY) -m pytest -m "not slow"

test-nojit: $(STAMP) bytecode
	NUMBA_DISABLE_JIT=1 $(PY) -m pytest -m nojit -p no:cacheprovider

## test-slurm: the tests marked slurm on a single-node SLURM that ci/slurm/ installs (apt, when
## missing), starts on this host and stops afterwards; needs root (not in make test)
test-slurm: $(STAMP) bytecode
	PY=$(abspath $(PY)) ci/slurm/run-tests.sh

## paper: run the workflow (workflow/Snakefile) with the local profile, then build the report
paper: $(STAMP) bytecode
	snakemake --profile profiles/local --cores $(CORES)
	snakemake --profile profiles/local --report results/report.html
	@echo "results/report.html: opens with the key numbers (results/report/key_numbers.rst), then the figures in the paper's order"

## browser: Debian's chromium, which the report's browser test opens results/report.html in
## (ci/browser/install.sh: apt, when missing and we are root; else the test is skipped, on CI failed)
browser:
	@ci/browser/install.sh || echo "note: the report's browser test needs chromium (apt-get install chromium)"

## udunits: the udunits2 C library the CF checker (cfchecker, a test extra) loads; installed
## with apt-get when it is missing and we are root (CI), else a note says what to install
udunits:
	@if ! ldconfig -p 2>/dev/null | grep -q libudunits2; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    apt-get install -y -q libudunits2-0 >/dev/null 2>&1 || \
	      { apt-get update -q >/dev/null && apt-get install -y -q libudunits2-0 >/dev/null; }; \
	  else \
	    echo "note: tests/io/test_cf_conventions.py needs the udunits2 C library" \
	         "(Debian/Ubuntu: sudo apt-get install libudunits2-0)"; \
	  fi; \
	fi

## bytecode: the package's .pyc files (only those out of date are written). pip compiles what it
## installs, but not an editable checkout, and with PYTHONDONTWRITEBYTECODE set (as on this
## project's CI) Python never writes them: every dsac command and workflow job compiled the
## package's sources again, ~0.1 s of a 0.6 s `dsac fixed-point`
bytecode: $(STAMP)
	@$(PY) -m compileall -q dsac >/dev/null

lint: $(STAMP)
	$(VENV)/bin/ruff check dsac tests workflow benchmarks tools

bench: $(STAMP) bytecode
	$(PY) benchmarks/leap.py

clean:
	rm -rf results/* .snakemake .pytest_cache .hypothesis
	@mkdir -p results
