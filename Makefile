# One entry point: `make report` builds build/report.pdf from a fresh clone, `make test` grades.
# Run `make help` for the list of targets.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
.SUFFIXES:
MAKEFLAGS += --no-builtin-rules
# Notebooks are independent: run as many at once as there are cores, each one's output kept
# together (override with `make JOBS=1 report`).
JOBS ?= $(shell nproc 2>/dev/null || echo 1)
MAKEFLAGS += --jobs=$(JOBS) --output-sync=target
.DEFAULT_GOAL := help

PYTHON ?= python3.11
VENV := .venv
VPY := $(VENV)/bin/python
VENV_OK := $(VENV)/.installed

# Reproducibility: the build's clock is the last commit's, everything in UTC, single-threaded BLAS.
export SOURCE_DATE_EPOCH := $(shell git log -1 --format=%ct 2>/dev/null || echo 0)
export FORCE_SOURCE_DATE := 1
export TZ := UTC
export LC_ALL := C.UTF-8
export PYTHONHASHSEED := 0
export OPENBLAS_NUM_THREADS := 1
export OMP_NUM_THREADS := 1
export MKL_NUM_THREADS := 1
export TQDM_DISABLE := 1
export PYDEVD_DISABLE_FILE_VALIDATION := 1

TEX_PACKAGES := texlive-latex-base texlive-latex-recommended texlive-latex-extra \
                texlive-science texlive-fonts-recommended lmodern latexmk

NOTEBOOKS := $(sort $(wildcard notebooks/*.ipynb))
STEMS := $(notdir $(basename $(NOTEBOOKS)))
EXECUTED := $(patsubst notebooks/%.ipynb,build/notebooks/%.ipynb,$(NOTEBOOKS))
REPORTING_SRC := $(sort $(wildcard src/bellman/reporting/*.py src/bellman/reporting/sections/*.py))
REPORT_SRC := $(sort $(wildcard report/*.tex report/sections/*.tex))

# The commit, recorded in a file that changes only when the commit (or cleanliness) does.
$(shell mkdir -p build && { git rev-parse HEAD 2>/dev/null; git status --porcelain --untracked-files=no 2>/dev/null | sed 's/^/dirty: /'; } > build/.commit.tmp && { cmp -s build/.commit.tmp build/.commit || mv build/.commit.tmp build/.commit; } ; rm -f build/.commit.tmp)

.PHONY: help report test lab clean lock check-reproducible tex-check bench lint venv grade submission-template mutation

help: ## List the targets
	@echo "Targets (see README.md):"
	@grep -hE '^[a-zA-Z_-]+:.*## ' $(firstword $(MAKEFILE_LIST)) | sed -E 's/:.*## /\t/' | awk -F'\t' '{printf "  make %-20s %s\n", $$1, $$2}'

# --- the virtual environment, from the lock ------------------------------------------------
$(VENV_OK): requirements.lock pyproject.toml
	@command -v $(PYTHON) >/dev/null || { echo "ERROR: $(PYTHON) not found; install Python 3.11 (Debian: apt-get install python3.11 python3.11-venv)"; exit 1; }
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' || { echo "ERROR: $(PYTHON) is not Python 3.11"; exit 1; }
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --disable-pip-version-check --require-hashes --no-deps -r requirements.lock
	$(VPY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	$(VPY) -m pip check
	touch $@

venv: $(VENV_OK) ## Create .venv from requirements.lock (done by every target that needs it)

lock: ## Regenerate requirements.lock from pyproject.toml (needs network access to PyPI)
	rm -rf build/lockenv
	$(PYTHON) -m venv build/lockenv
	build/lockenv/bin/pip install --quiet uv
	build/lockenv/bin/uv pip compile pyproject.toml --extra dev --extra bench --generate-hashes \
	  --python-version 3.11 --python-platform x86_64-manylinux_2_28 --no-header -o requirements.lock
	rm -rf build/lockenv

# --- TeX Live from Debian, when missing -----------------------------------------------------
tex-check:
	@if ! command -v latexmk >/dev/null || ! kpsewhich cleveref.sty siunitx.sty algpseudocode.sty lmodern.sty >/dev/null; then \
	  if [ "$$(id -u)" = 0 ]; then \
	    echo "TeX Live is missing: installing it from Debian's packages"; \
	    export DEBIAN_FRONTEND=noninteractive; \
	    apt-get update -qq && apt-get install -y -qq --no-install-recommends $(TEX_PACKAGES) >/dev/null; \
	  else \
	    echo "ERROR: TeX Live (latexmk) is missing. Install it with:"; \
	    echo "  sudo apt-get update && sudo apt-get install -y --no-install-recommends $(TEX_PACKAGES)"; \
	    exit 1; \
	  fi; \
	fi

# --- notebooks -> executed copies, HTML, fragments, figures ----------------------------------
build/notebooks/%.ipynb: notebooks/%.ipynb $(VENV_OK) src/bellman/reporting/run_notebook.py
	@echo "executing notebooks/$*.ipynb"
	$(VPY) -m bellman.reporting.run_notebook $<

-include $(wildcard build/deps/*.d)

build/results.json: $(EXECUTED) build/.commit $(REPORTING_SRC) requirements.lock
	$(VPY) -m bellman.reporting.build results $(STEMS)

build/generated/manifest.json: build/results.json $(REPORTING_SRC)
	$(VPY) -m bellman.reporting.build tex

build/report.pdf: $(REPORT_SRC) build/generated/manifest.json $(EXECUTED) | tex-check
	@mkdir -p build/latex
	cd report && TEXINPUTS=.:../build//: latexmk -pdf -halt-on-error -interaction=nonstopmode -file-line-error \
	  -outdir=../build/latex -usepretex='\pdftrailerid{}\pdfsuppressptexinfo=-1' main.tex >../build/latex/latexmk.log 2>&1 \
	  || { grep -E -A4 '^(\./)?[^ ]+\.tex:[0-9]+: |^! ' ../build/latex/main.log | head -30 || tail -40 ../build/latex/latexmk.log; \
	       echo "ERROR: LaTeX failed (first error above); full log: build/latex/main.log"; exit 1; }
	cp build/latex/main.pdf $@.tmp && mv $@.tmp $@
	@echo "built $@"

report: tex-check build/report.pdf ## Build build/report.pdf (venv, TeX, notebooks, results.json, LaTeX)

# --- tests -------------------------------------------------------------------------------------
test: $(VENV_OK) ## Run every test; ends with one line per homework question
	$(VPY) -m pytest

# Mutation testing (README "Mutation testing"): not part of `make test` or CI, it takes hours.
# SURVIVORS=1 re-tests only the survivors (and mutants no test covered) of MODULE.
MODULE ?=
SURVIVORS ?=
mutation: $(VENV_OK) ## Mutation testing with mutmut (MODULE=learning, learning/td, envs...); kill rates per module and layer
	@$(VPY) -c 'import mutmut' 2>/dev/null || { echo "ERROR: mutmut is missing from .venv; it is in the dev extra (pip install 'mutmut==3.8.1')"; exit 1; }
	nice -n 19 $(VPY) tools/mutation_run.py $(if $(SURVIVORS),--survivors,) $(MODULE)

lint: $(VENV_OK) ## ruff check and format check
	$(VPY) -m ruff check src tests
	$(VPY) -m ruff format --check src tests

# --- grading a student's submission (docs/submission.md) ---------------------------------------
grade: $(VENV_OK) ## Grade one folder (SUBMISSION=<folder>) or every folder in SUBMISSIONS=<dir>
	+@if [ -n "$(SUBMISSIONS)" ]; then \
	  $(VPY) -m bellman.grading grade-all "$(SUBMISSIONS)" --out-dir build/grade; \
	elif [ -n "$(SUBMISSION)" ]; then \
	  $(VPY) -m bellman.grading grade "$(SUBMISSION)" --out build/grade/results.json; \
	else \
	  echo "usage: make grade SUBMISSION=<folder>  or  make grade SUBMISSIONS=<directory of folders>"; \
	  exit 2; \
	fi

submission-template: $(VENV_OK) ## Write the submission template to build/grade/submission-template/
	$(VPY) -m bellman.grading template build/grade/submission-template

lab: $(VENV_OK) ## Open Jupyter Lab on notebooks/ with the project's kernel
	$(VENV)/bin/jupyter lab --notebook-dir=notebooks $(if $(filter 0,$(shell id -u)),--allow-root,)

check-reproducible: ## Build the report twice in two fresh clones and compare every artefact's hash
	bash tools/check_reproducible.sh

bench: $(VENV_OK) ## Benchmarks: print speed ratios measured side by side, write build/bench.json
	$(VPY) benchmarks/bench.py

clean: ## Remove build/ (keeps .venv); `rm -rf .venv` removes the environment too
	rm -rf build
