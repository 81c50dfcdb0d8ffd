# lamarckctl — developer targets. `make help` lists them.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
DB     ?= demo/lamarckctl.db

.DEFAULT_GOAL := help
.PHONY: help venv demo test test-slow test-slurm test-machines lint format bench clean docs tables

help:  ## list the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  %-11s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --disable-pip-version-check --upgrade pip
	@# -qq: errors only; setuptools' notice that every editable install gets is not a warning.
	$(BIN)/pip install -qq -e '.[dev,reproducible,gpu]'
	@touch $(STAMP)

venv: $(STAMP)  ## create .venv and install lamarckctl with dev extras (exact numeric versions, warp engine)

# The demo ends by reading its export in pandas: the analysis extra (pandas, pyarrow).
$(VENV)/.analysis: $(STAMP)
	$(BIN)/pip install -qq -e '.[dev,reproducible,gpu,analysis]'
	@touch $(VENV)/.analysis

demo: $(VENV)/.analysis  ## run a small real experiment end to end (demo preset)
	bash scripts/demo.sh $(DB)

test: $(STAMP)  ## run the default (fast) test suite
	$(BIN)/python -m pytest

test-slow: $(STAMP)  ## run every test, the slow ones too (not the SLURM or machines ones)
	$(BIN)/python -m pytest -m 'not slurm and not machines'

test-machines: $(STAMP)  ## cross-kernel proof of portable arithmetic (where the site sets no kernel)
	$(BIN)/python -m pytest -m machines tests/driver/test_driver_machines.py -v

test-slurm: $(STAMP)  ## SLURM on this machine: up, runs through it, down (root; installs slurm)
	$(BIN)/pip install --quiet -e '.[dev,reproducible,gpu,slurm]'
	$(BIN)/python -m pytest -m slurm tests/slurm -v --timeout=1200

lint: $(STAMP)  ## ruff (lint + format check) and mypy
	$(BIN)/ruff check lamarckctl tests studies
	$(BIN)/ruff format --check lamarckctl tests studies
	$(BIN)/mypy lamarckctl studies

format: $(STAMP)  ## apply ruff's formatting and fixes
	$(BIN)/ruff format lamarckctl tests studies
	$(BIN)/ruff check --fix lamarckctl tests studies

bench: $(STAMP)  ## speed benchmarks (ratios measured side by side)
	$(BIN)/lamarckctl bench learn

docs: $(STAMP)  ## regenerate docs/cli.md from the CLI
	$(BIN)/python -m lamarckctl.cli.docgen > docs/cli.md

tables: $(STAMP)  ## regenerate the studies' tables and figures in docs/ from their committed files
	$(BIN)/python -m studies.replication.tables docs/replication --update docs/replication.md
	$(BIN)/python -m studies.replication.tables docs/replication --against docs/replication/unpinned \
		--first-form docs/replication/first-form-runs.csv --update docs/replication.md
	$(BIN)/python -m studies.replication.tables docs/replication-code --update docs/replication-code.md
	$(BIN)/python -m studies.replication.regimes docs/replication docs/replication-code \
		--transfer docs/transfer --update docs/replication-code.md
	$(BIN)/python -m studies.inheritance.tables docs/inheritance --figures --update docs/inheritance.md
	$(BIN)/python -m studies.transfer.tables docs/transfer --figures --update docs/transfer.md
	$(BIN)/python -m studies.transfer.tables docs/transfer/pilot --pilot --update docs/transfer.md

clean:  ## remove the virtual environment and caches
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache demo
