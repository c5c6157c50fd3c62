# The two commands of the README: `make serve` and `make test`.
# Each creates .venv (once), installs the pinned stack from the lock files, then runs.
# A stamp file per stage keeps repeated runs fast; editing a lock file or pyproject.toml
# reinstalls.

PYTHON ?= $(shell command -v python3.11 2>/dev/null || command -v python3)
VENV ?= .venv
HOST ?= 127.0.0.1
PORT ?= 8000
PYTEST_ARGS ?=
BIN := $(VENV)/bin

.PHONY: serve test openapi clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(VENV)/.stamp-run: requirements.lock pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -r requirements.lock
	$(BIN)/python -m pip install --no-deps -e .
	touch $@

$(VENV)/.stamp-test: requirements-test.lock $(VENV)/.stamp-run
	$(BIN)/python -m pip install -r requirements-test.lock
	touch $@

serve: $(VENV)/.stamp-run
	$(BIN)/python -m app.server --host $(HOST) --port $(PORT)

test: $(VENV)/.stamp-test
	$(BIN)/python -m pytest $(PYTEST_ARGS)

openapi: $(VENV)/.stamp-run
	$(BIN)/python -m app.openapi

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis
