# Reproduction harness for Aziz (2025). `make help` lists every target.
SHELL := /bin/bash
PY ?= python3.11
VENV ?= .venv
PYTHON := $(VENV)/bin/python
PROFILE ?= quick
EXECUTOR ?= local
WORKERS ?=
RESULTS ?= results
# where reproduce-chN trains (not committed): a fresh reproduction, compared with RESULTS' records
RUNS ?= runs
ARGS ?=
# pytest-xdist processes for `make test` (0: one process); the Ray tests share one of them
TEST_WORKERS ?= 2
export AZIZ_DATA_DIR ?= $(abspath ../shared/data)
WORKERS_FLAG := $(if $(WORKERS),--workers $(WORKERS),)


.PHONY: help system-deps setup lint test test-fast smoke reproduce-ch3 reproduce-ch4 reproduce-ch6 reproduce-ch7 figures bench clean-results

help: ## this list
	@grep -E '^[a-zA-Z0-9_-]+:.*?## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*?## "}; {printf "  %-16s %s\n", $$1, $$2}'
	@echo ""
	@echo "  variables: PROFILE=smoke|quick|medium|full (default quick)  EXECUTOR=local|ray  WORKERS=N"
	@echo "             RESULTS=dir (the committed records; default results)  RUNS=dir (reproduce-chN's own; default runs)"
	@echo "             AZIZ_DATA_DIR (data sets; default ../shared/data)"
	@echo ""
	@echo "  profiles: smoke (the pipeline in minutes, CI; numbers say nothing), quick (reduced budgets), medium (one"
	@echo "  claim decided on a small machine, over several sessions), full (the thesis's budgets, a Ray cluster)."
	@echo "  Their jobs and CPU-hours per chapter: README.md's profile table; for this machine: python -m harness run chN --profile P --dry-run"

# Debian packages: libosmesa6 for MuJoCo's offscreen renders (Figure 3.3) and dataset-fashion-mnist
# (chapters 6-7, IDX files in /usr/share/datasets/fashion-mnist). Installed when missing and we are
# root (CI, containers); otherwise a hint is printed and what needs them is reported missing.
DEB_PACKAGES := libosmesa6 dataset-fashion-mnist

system-deps: ## Debian packages (as root): libosmesa6 (offscreen renders), dataset-fashion-mnist
	@missing=$$(for p in $(DEB_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -z "$$missing" ]; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
		echo "installing $$missing"; (apt-get update -qq || true) && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	else echo "note: install $$missing (apt-get) for offscreen renders and Fashion-MNIST"; fi

$(VENV)/.installed: pyproject.toml
	@$(MAKE) --no-print-directory system-deps
	@test -x $(PYTHON) || $(PY) -m venv $(VENV)
	$(PYTHON) -m pip install -q --upgrade pip
	# torch first and pinned: this machine holds its CPU build; an unpinned torch pulls a CUDA build
	$(PYTHON) -m pip install -q torch==2.13.0
	$(PYTHON) -m pip install -q -e '.[test]'
	@touch $@

setup: $(VENV)/.installed ## create .venv (if missing) and install the project with its test extras

lint: setup ## ruff (pyflakes, pycodestyle, import order, pyupgrade, bugbear; settings in pyproject.toml)
	$(VENV)/bin/ruff check .

test: setup lint ## lint, then the test suite, TEST_WORKERS=2 processes (serial: TEST_WORKERS=0)
	$(PYTHON) -m pytest -q -n $(TEST_WORKERS) --dist loadgroup $(ARGS)

test-fast: setup ## the tests that take seconds (no sweeps, no Ray)
	$(PYTHON) -m pytest -q -m "not slow and not ray" $(ARGS)

smoke: setup ## every chapter that exists, at the smoke budget
	@for ch in $$($(PYTHON) -c "from harness.config import chapters; print(' '.join(c for c in chapters() if c.startswith('ch')))"); do \
		$(PYTHON) -m harness run $$ch --profile smoke --executor $(EXECUTOR) $(WORKERS_FLAG) --results $(RESULTS) || exit $$?; \
	done

# reproduce-chN trains into RUNS (default runs/, not committed; resumed there), then compares its verdicts
# with the committed reference records of the same profile (RESULTS)
define reproduce
	@$(PYTHON) -m harness.compare $(1) --profile $(PROFILE) --reference $(RESULTS) --plan
	$(PYTHON) -m harness run $(1) --profile $(PROFILE) --executor $(EXECUTOR) $(WORKERS_FLAG) --results $(RUNS) $(ARGS)
	@$(PYTHON) -m harness.compare $(1) --profile $(PROFILE) --results $(RUNS) --reference $(RESULTS)
endef

reproduce-ch3: setup ## chapter 3 at PROFILE (default quick) into RUNS (default runs/), then its verdicts beside the committed ones
	$(call reproduce,ch3)

reproduce-ch4: setup ## chapter 4 at PROFILE (default quick), as reproduce-ch3
	$(call reproduce,ch4)

reproduce-ch6: setup ## chapter 6 at PROFILE (default quick), as reproduce-ch3 (data from AZIZ_DATA_DIR)
	$(call reproduce,ch6)

reproduce-ch7: setup ## chapter 7 at PROFILE (default quick), as reproduce-ch3 (data from AZIZ_DATA_DIR)
	$(call reproduce,ch7)

figures: setup ## redraw every chapter's figures, tables and REPORT.md from the records present (no training), then results/CLAIMS.md
	@for p in smoke quick medium full; do for ch in $$($(PYTHON) -c "from harness.config import chapters; print(' '.join(c for c in chapters() if c.startswith('ch')))"); do \
		if [ -d $(RESULTS)/$$p/$$ch ]; then $(PYTHON) -m harness report $$ch --profile $$p --results $(RESULTS) || exit $$?; fi; \
	done; done
	$(PYTHON) -m harness.report claims $(RESULTS)
	$(PYTHON) -m harness.costs --results $(RESULTS)

bench: setup ## speed and memory benchmarks, each against its named peer in the same run
	$(PYTHON) bench/run_all.py

clean-results: ## delete smoke results (quick and full records are kept)
	rm -rf $(RESULTS)/smoke
