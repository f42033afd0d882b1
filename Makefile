# One entry point: `make report` builds build/report.pdf from a fresh clone, `make test` grades.
# Run `make help` for the list of targets.

# GNU make 4 or newer (output sync, .SHELLFLAGS, ...). macOS ships GNU make 3.81.
ifeq ($(filter 4.% 5.% 6.% 7.%,$(MAKE_VERSION)),)
$(error GNU make 4 or newer is needed, this is make $(MAKE_VERSION). On macOS: `brew install make`, then run `gmake` instead of `make`)
endif

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
.SUFFIXES:
MAKEFLAGS += --no-builtin-rules
# Notebooks are independent: run as many at once as there are cores, each one's output kept
# together (override with `make JOBS=1 report`). `make lab` and `make kernel` are interactive:
# their output must reach the terminal at once (Jupyter prints its URL), so no output sync there.
JOBS ?= $(shell nproc 2>/dev/null || sysctl -n hw.ncpu 2>/dev/null || echo 1)
MAKEFLAGS += --jobs=$(JOBS)
ifeq ($(filter lab kernel,$(MAKECMDGOALS)),)
MAKEFLAGS += --output-sync=target
endif
.DEFAULT_GOAL := help

# The interpreter: PYTHON=... if given, else the newest of python3.13, python3.12, python3.11
# that runs. An existing .venv is kept whatever made it, unless PYTHON= names another version.
# A name such as python3.12 that does not run (a pyenv shim of a version not selected) is
# looked up among pyenv's installed versions. $(PY) is the interpreter found, computed once and
# only when a recipe needs it (a pyenv shim takes a moment to answer).
SUPPORTED_PYTHONS := python3.13 python3.12 python3.11
PYENV_VERSIONS := $(or $(PYENV_ROOT),$(HOME)/.pyenv)/versions
runs = $(if $(1),$(if $(shell $(1) -c 'import sys' 2>/dev/null && echo ok),$(1)))
find_python = $(or $(call runs,$(1)),$(call runs,$(lastword $(sort $(wildcard $(PYENV_VERSIONS)/$(patsubst python%,%,$(notdir $(1))).*/bin/$(notdir $(1)))))))
ifeq ($(origin PYTHON),undefined)
PYTHON := $(SUPPORTED_PYTHONS)
PYTHON_WHY := the newest that runs of $(SUPPORTED_PYTHONS)
else
PYTHON_WHY := set by PYTHON=$(PYTHON)
endif
PY = $(eval PY := $$(firstword $$(foreach p,$$(PYTHON),$$(call find_python,$$(p)))))$(PY)
VENV := .venv
VPY := $(VENV)/bin/python
VENV_OK := $(VENV)/.installed
ifneq ($(filter command line environment environment override,$(origin PYTHON)),)
ifneq ($(wildcard $(VENV_OK)),)
ifneq ($(shell $(VPY) -c 'import sys; print(*sys.version_info[:2])' 2>/dev/null),$(shell $(PY) -c 'import sys; print(*sys.version_info[:2])' 2>/dev/null))
$(VENV_OK): venv-for-another-python
.PHONY: venv-for-another-python
venv-for-another-python:
	@echo ".venv was made by Python $$($(VPY) -c 'import platform; print(platform.python_version())'), PYTHON=$(PYTHON) is another: rebuilding it"
endif
endif
endif
KERNEL_NAME := bellman
KERNEL_DISPLAY := Python 3 (bellman)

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
# matplotlib's font cache lists absolute paths of the fonts inside one venv; shared between venvs
# (~/.cache/matplotlib) it goes stale when one is rebuilt, so each venv keeps its own.
export MPLCONFIGDIR := $(CURDIR)/$(VENV)/mplconfig

NOTEBOOKS := $(sort $(wildcard notebooks/*.ipynb))
STEMS := $(notdir $(basename $(NOTEBOOKS)))
EXECUTED := $(patsubst notebooks/%.ipynb,build/notebooks/%.ipynb,$(NOTEBOOKS))
REPORTING_SRC := $(sort $(wildcard src/bellman/reporting/*.py src/bellman/reporting/sections/*.py src/bellman/schema/*.py))
REPORT_SRC := $(sort $(wildcard report/*.tex report/sections/*.tex))

# The commit, recorded in a file that changes only when the commit (or cleanliness) does.
# Outside a git checkout (a source archive) it is empty: `|| true`, as $(shell) runs with pipefail.
$(shell mkdir -p build && { git rev-parse HEAD 2>/dev/null || true; { git status --porcelain --untracked-files=no 2>/dev/null || true; } | sed 's/^/dirty: /'; } > build/.commit.tmp && { cmp -s build/.commit.tmp build/.commit || mv build/.commit.tmp build/.commit; } ; rm -f build/.commit.tmp)

.PHONY: help report test test-all coverage lab kernel clean lock check-reproducible tex-check bench lint venv grade submission-template mutation

help: ## List the targets
	@echo "Targets (see README.md):"
	@grep -hE '^[a-zA-Z_-]+:.*## ' $(firstword $(MAKEFILE_LIST)) | sed -E 's/:.*## /\t/' | awk -F'\t' '{printf "  make %-20s %s\n", $$1, $$2}'

# --- the virtual environment, from the lock ------------------------------------------------
$(VENV_OK): requirements.lock pyproject.toml
	@[ -n "$(PY)" ] || { echo "ERROR: $(if $(filter undefined,$(origin PYTHON)),none of $(SUPPORTED_PYTHONS) runs here,PYTHON=$(PYTHON) does not run). Install Python 3.11 or newer"; \
	  echo "  (Debian/Ubuntu: sudo apt-get install python3 python3-venv; Fedora: sudo dnf install python3;"; \
	  echo "  macOS: brew install python@3.13) or name one: make PYTHON=/path/to/python3 ..."; exit 1; }
	@$(PY) -c 'import sys; sys.exit(sys.version_info < (3, 11))' || { \
	  echo "ERROR: $(PY) is Python $$($(PY) -c 'import platform; print(platform.python_version())'); bellman needs Python 3.11 or newer (3.11, 3.12 and 3.13 are tested): make PYTHON=python3.13 ..."; exit 1; }
	@echo "using Python $$($(PY) -c 'import platform, sys; print(platform.python_version(), "at", sys.executable)') ($(PYTHON_WHY))"
	rm -rf $(VENV)
	$(PY) -m venv $(VENV) || { echo "ERROR: $(PY) -m venv failed (Debian/Ubuntu: sudo apt-get install python3-venv)"; exit 1; }
	$(VPY) -m pip install --quiet --disable-pip-version-check --require-hashes --no-deps -r requirements.lock
	$(VPY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	$(VPY) -m pip check
	$(VPY) -m ipykernel install --sys-prefix --name $(KERNEL_NAME) --display-name "$(KERNEL_DISPLAY)" >/dev/null
	@# matplotlib's font cache (in MPLCONFIGDIR, inside the venv) is built once here, not by the
	@# first notebooks of a build, each of which would otherwise build it again at the same time.
	$(VPY) -c 'import matplotlib.font_manager'
	touch $@

venv: $(VENV_OK) ## Create .venv from requirements.lock, with the `bellman` Jupyter kernel in it

lock: ## Regenerate requirements.lock from pyproject.toml: one universal hashed lock (needs PyPI)
	rm -rf build/lockenv
	$(PY) -m venv build/lockenv
	build/lockenv/bin/pip install --quiet --disable-pip-version-check uv
	build/lockenv/bin/uv pip compile pyproject.toml --extra dev --extra bench --generate-hashes \
	  --universal --fork-strategy fewest --python-version 3.11 --custom-compile-command "make lock" \
	  -o requirements.lock
	rm -rf build/lockenv

# --- TeX: any latexmk on the PATH (TeX Live, MacTeX, BasicTeX); installed on Debian as root -----
ifeq ($(shell command -v latexmk 2>/dev/null),)
ifneq ($(wildcard /Library/TeX/texbin/latexmk),)
export PATH := /Library/TeX/texbin:$(PATH)
endif
endif
TEX_STY := cleveref.sty siunitx.sty algorithm.sty algpseudocode.sty lmodern.sty enumitem.sty \
           mathtools.sty microtype.sty caption.sty subcaption.sty booktabs.sty float.sty
TEX_PACKAGES := texlive-latex-base texlive-latex-recommended texlive-latex-extra \
                texlive-science texlive-fonts-recommended lmodern latexmk
TEX_FEDORA := latexmk texlive-collection-latexrecommended texlive-cleveref texlive-siunitx \
              texlive-algorithms texlive-algorithmicx texlive-enumitem texlive-caption texlive-lm
TEX_TLMGR := latexmk lm cleveref siunitx algorithms algorithmicx enumitem mathtools microtype \
             caption booktabs float geometry xcolor
tex-check:
	@if ! command -v latexmk >/dev/null || ! kpsewhich $(TEX_STY) >/dev/null; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "TeX Live is missing: installing it from Debian's packages"; \
	    export DEBIAN_FRONTEND=noninteractive; \
	    apt-get update -qq && apt-get install -y -qq --no-install-recommends $(TEX_PACKAGES) >/dev/null; \
	  else \
	    echo "ERROR: LaTeX (latexmk and the packages $(TEX_STY)) is missing. Install it with:"; \
	    if [ "$$(uname -s)" = Darwin ]; then \
	      echo "  brew install --cask mactex-no-gui      # full MacTeX, or the smaller BasicTeX:"; \
	      echo "  brew install --cask basictex && eval \"\$$(/usr/libexec/path_helper)\" \\"; \
	      echo "    && sudo tlmgr update --self && sudo tlmgr install $(TEX_TLMGR)"; \
	    elif command -v apt-get >/dev/null; then \
	      echo "  sudo apt-get update && sudo apt-get install -y --no-install-recommends $(TEX_PACKAGES)"; \
	    elif command -v dnf >/dev/null; then \
	      echo "  sudo dnf install -y $(TEX_FEDORA)"; \
	    else \
	      echo "  TeX Live (https://tug.org/texlive/), then: tlmgr install $(TEX_TLMGR)"; \
	    fi; \
	    exit 1; \
	  fi; \
	fi

# --- notebooks -> executed copies, HTML, fragments, figures ----------------------------------
build/notebooks/%.ipynb: notebooks/%.ipynb $(VENV_OK) src/bellman/reporting/run_notebook.py
	@echo "executing notebooks/$*.ipynb"
	$(VPY) -m bellman.reporting.run_notebook $<

-include $(wildcard build/deps/*.d)

# The merged results must match the schema (src/bellman/schema/): every key declared. The
# pipeline tests' fake project, with keys of its own, sets RESULTS_SCHEMA= (no check).
RESULTS_SCHEMA ?= bellman.schema

build/results.json: $(EXECUTED) build/.commit $(REPORTING_SRC) requirements.lock
	$(VPY) -m bellman.reporting.build results $(STEMS) --schema '$(RESULTS_SCHEMA)'

# The section renderers (a test points this at a tiny fake project's own package).
TEX_SECTIONS ?= bellman.reporting.sections

build/generated/manifest.json: build/results.json $(REPORTING_SRC) $(REPORT_SRC)
	$(VPY) -m bellman.reporting.build tex --sections $(TEX_SECTIONS)

# LaTeX runs in a fresh folder every time (build/latex.new; on failure kept as build/latex):
# an interrupted run can leave no truncated .aux or .fdb_latexmk behind for the next one to
# trip over, and every PDF is made as a clean build makes it. TEXINPUTS lists build/ itself
# (the report inputs generated/... and figures/...), not its subfolders, so no leftover copy
# of a generated file can be found in place of the current one.
build/report.pdf: $(REPORT_SRC) build/generated/manifest.json $(EXECUTED) | tex-check
	@rm -rf build/latex.new build/.generated.*
	@mkdir -p build/latex.new
	cd report && TEXINPUTS=.:../build: latexmk -pdf -halt-on-error -interaction=nonstopmode -file-line-error \
	  -outdir=../build/latex.new -usepretex='\pdftrailerid{}\pdfsuppressptexinfo=-1' main.tex >../build/latex.new/latexmk.log 2>&1 \
	  || { grep -E -A4 '^(\./)?[^ ]+\.tex:[0-9]+: |^! ' ../build/latex.new/main.log | head -30 || tail -40 ../build/latex.new/latexmk.log; \
	       rm -rf ../build/latex; mv ../build/latex.new ../build/latex; \
	       echo "ERROR: LaTeX failed (first error above); full log: build/latex/main.log"; exit 1; }
	@# LaTeX's working folder is kept only when LaTeX fails (above): its files (the log with
	@# the checkout's path and memory counts, latexmk's database with file times) differ from
	@# build to build, and build/ holds only files that two builds of one commit write byte for
	@# byte alike (make check-reproducible).
	cp build/latex.new/main.pdf $@.tmp
	rm -rf build/latex build/latex.new && mv $@.tmp $@
	@echo "built $@"

report: tex-check build/report.pdf ## Build build/report.pdf (venv, TeX, notebooks, results.json, LaTeX)

# --- tests -------------------------------------------------------------------------------------
# pytest-xdist spreads the tests over the cores (`-n auto`; an `xdist_group` stays on one worker);
# `pytest` alone runs them in one process. PYTHONDONTWRITEBYTECODE is cleared for pytest only, so
# that it keeps its assertion-rewritten test modules in __pycache__ (ignored by git) instead of
# rewriting all of them on every run: where the variable is set, collection takes twice as long.
PYTEST := PYTHONDONTWRITEBYTECODE= $(VPY) -m pytest
test: $(VENV_OK) ## Run the tests (the slow ones excepted); ends with one line per homework question
	$(PYTEST) -n auto --dist loadgroup --hypothesis-profile=fast

test-all: $(VENV_OK) ## Run every test, the slow ones (marked `slow`) included
	$(PYTEST) -n auto --dist loadgroup --hypothesis-profile=thorough -m ''

# Line and branch coverage of the fast tests, by coverage.py (pinned in requirements.lock, where
# mutmut brings it). Code that runs in other processes (the CartPole workers, the grader's
# contained student process, notebook kernels) is not measured.
coverage: $(VENV_OK) ## Line and branch coverage of src/bellman by `make test`'s tests (build/coverage/)
	@mkdir -p build/coverage
	$(VPY) -m coverage run --branch --source=bellman --data-file=build/coverage/data -m pytest -q
	$(VPY) -m coverage report --data-file=build/coverage/data --sort=cover | tee build/coverage/report.txt

# Mutation testing (README "Mutation testing"): not part of `make test` or CI, it takes hours.
# SURVIVORS=1 re-tests only the survivors (and mutants no test covered) of MODULE.
MODULE ?=
SURVIVORS ?=
# SAMPLE=N tests a seeded random sample of N mutants per layer (or per MODULE); SEED=S picks it.
SAMPLE ?=
SEED ?= 0
mutation: $(VENV_OK) ## Mutation testing with mutmut (MODULE=learning, learning/td, envs...); kill rates per module and layer
	@$(VPY) -c 'import mutmut' 2>/dev/null || { echo "ERROR: mutmut is missing from .venv; it is in the dev extra (pip install 'mutmut==3.8.1')"; exit 1; }
	nice -n 19 $(VPY) tools/mutation_run.py --jobs $(JOBS) $(if $(SURVIVORS),--survivors,) $(if $(SAMPLE),--sample $(SAMPLE) --seed $(SEED),) $(MODULE)

lint: $(VENV_OK) ## ruff check and format check of src, tests and notebooks; notebooks without outputs
	$(VPY) -m ruff check src tests benchmarks notebooks tools
	$(VPY) -m ruff format --check src tests benchmarks notebooks tools
	$(VPY) tools/check_notebooks.py $(NOTEBOOKS)

# --- grading a student's submission (docs/submission.md) ---------------------------------------
# The folder names reach the shell as environment variables, never pasted into the command:
# a name with backticks or $(...) is a name, not a command.
grade: $(VENV_OK) ## Grade one folder (SUBMISSION=<folder>) or every folder in SUBMISSIONS=<dir>
	+@if [ -n "$${SUBMISSIONS:-}" ]; then \
	  $(VPY) -m bellman.grading grade-all "$$SUBMISSIONS" --out-dir build/grade; \
	elif [ -n "$${SUBMISSION:-}" ]; then \
	  $(VPY) -m bellman.grading grade "$$SUBMISSION" --out build/grade/results.json; \
	else \
	  echo "usage: make grade SUBMISSION=<folder>  or  make grade SUBMISSIONS=<directory of folders>"; \
	  exit 2; \
	fi

.PHONY: autograder
autograder: $(VENV_OK) ## Gradescope's build/grade/autograder.zip (WEIGHTS=<the course's weights.toml>)
	$(VPY) -m bellman.grading autograder --out build/grade/autograder.zip $${WEIGHTS:+--weights "$$WEIGHTS"}

submission-template: $(VENV_OK) ## Write the submission template to build/grade/submission-template/
	$(VPY) -m bellman.grading template build/grade/submission-template

# JUPYTER_PATH puts the venv's kernels first, so `bellman` is this checkout's even when a user-level
# kernelspec of that name exists. Its output is not synced (see MAKEFLAGS above): the URL shows at once.
lab: $(VENV_OK) ## Jupyter Lab on notebooks/ with the `bellman` kernel (prints its URL at once)
	JUPYTER_PATH="$(abspath $(VENV))/share/jupyter$${JUPYTER_PATH:+:$$JUPYTER_PATH}" \
	  $(VENV)/bin/jupyter lab --notebook-dir=notebooks $(if $(filter 0,$(shell id -u)),--allow-root,)

kernel: $(VENV_OK) ## Install the `bellman` kernel for your own Jupyter / VS Code (user kernelspec)
	$(VPY) -m ipykernel install --user --name $(KERNEL_NAME) --display-name "$(KERNEL_DISPLAY)"
	@echo "kernel '$(KERNEL_DISPLAY)' runs $(abspath $(VPY)); pick it in Jupyter or VS Code"

check-reproducible: ## Build the report twice in two fresh clones and compare every artefact's hash
	bash tools/check_reproducible.sh

bench: $(VENV_OK) ## Benchmarks: print speed ratios measured side by side, write build/bench.json
	$(VPY) benchmarks/bench.py

clean: ## Remove build/ (keeps .venv); `rm -rf .venv` removes the environment too
	rm -rf build
