# Two entry points for a new user: `make reproduce` and `make test`. Both are idempotent.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
# Marker that the project is installed into the venv with the current pyproject.toml.
INSTALLED := $(VENV)/.installed
TEST_INSTALLED := $(VENV)/.installed-test

.PHONY: reproduce rebuild test install clean-venv
# The lock and the evaluation's episodes as committed (HEAD's, else the working copy's), kept while `dvc repro`
# rewrites them, to check the regenerated outputs against; and the platform of the machine that built them.
REFERENCE := .dvc/tmp/committed
PLATFORM := reports/platform.json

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
# and the recordings (a few minutes), and `quadrl verify` checks that every output equals the committed lock; on a
# machine of another kind than $(PLATFORM) names, that the evaluation agrees with the committed episodes instead.
reproduce: $(INSTALLED)
	mkdir -p $(REFERENCE)
	git show HEAD:dvc.lock > $(REFERENCE)/dvc.lock 2>/dev/null || cp dvc.lock $(REFERENCE)/dvc.lock
	git show HEAD:reports/evaluation/episodes.csv > $(REFERENCE)/episodes.csv 2>/dev/null \
		|| cp reports/evaluation/episodes.csv $(REFERENCE)/episodes.csv
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/dvc repro
	$(BIN)/quadrl verify --reference $(REFERENCE)/dvc.lock --current dvc.lock \
		--reference-episodes $(REFERENCE)/episodes.csv --reference-platform $(PLATFORM)

# Every stage from scratch: the teacher, the student and the whole ablation retrain (2-3 hours on 2 cores), then
# the record of this machine's floating-point platform, which `make reproduce` compares with.
rebuild: $(INSTALLED)
	rm -rf data/checkpoints
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/dvc repro --force
	$(BIN)/quadrl platform --out $(PLATFORM)

test: $(TEST_INSTALLED)
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/python -m pytest

clean-venv:
	rm -rf $(VENV)
