# Two entry points for a new user: `make reproduce` and `make test`. Both are idempotent.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
# Marker that the project is installed into the venv with the current pyproject.toml.
INSTALLED := $(VENV)/.installed
TEST_INSTALLED := $(VENV)/.installed-test

.PHONY: reproduce test install clean-venv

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

reproduce: $(INSTALLED)
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/dvc repro

test: $(TEST_INSTALLED)
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/python -m pytest

clean-venv:
	rm -rf $(VENV)
