# Two entry points for a new user: `make reproduce` and `make test`. Both are idempotent.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
# Marker that the project is installed into the venv with the current pyproject.toml.
INSTALLED := $(VENV)/.installed
TEST_INSTALLED := $(VENV)/.installed-test

.PHONY: reproduce rebuild test install clean-venv
# The lock as committed, kept while `dvc repro` rewrites dvc.lock, to check the regenerated outputs against.
LOCK_BEFORE := .dvc/tmp/dvc.lock.committed

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(INSTALLED): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	$(BIN)/rerun analytics disable >/dev/null 2>&1 || true
	touch $@

$(TEST_INSTALLED): pyproject.toml $(INSTALLED)
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $@

install: $(INSTALLED)

# A fresh clone holds the final models and reports in git: `dvc repro` regenerates only the terrains, the rollouts
# and the recordings (a few minutes), and `quadrl verify` checks that every output equals the committed lock.
reproduce: $(INSTALLED)
	mkdir -p $(dir $(LOCK_BEFORE)) && cp dvc.lock $(LOCK_BEFORE)
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/dvc repro
	$(BIN)/quadrl verify --reference $(LOCK_BEFORE) --current dvc.lock

# Every stage from scratch: the teacher, the student and the whole ablation retrain (about 90 minutes on 2 cores).
rebuild: $(INSTALLED)
	rm -rf data/checkpoints
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/dvc repro --force

test: $(TEST_INSTALLED)
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/python -m pytest

clean-venv:
	rm -rf $(VENV)
