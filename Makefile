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
# Seed of the random property run; give it to replay a failed run: make test-random HYPOTHESIS_SEED=N
ifndef HYPOTHESIS_SEED
HYPOTHESIS_SEED := $(shell od -An -N4 -tu4 /dev/urandom | tr -d ' ')
endif

.PHONY: serve test test-random test-narrow openapi client clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(VENV)/.stamp-run: requirements.lock pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -r requirements.lock
	$(BIN)/python -m pip install --no-deps -e .
	touch $@

$(VENV)/.stamp-test: requirements-test.lock requirements-client.lock $(VENV)/.stamp-run
	$(BIN)/python -m pip install -r requirements-test.lock
	$(BIN)/python -m pip install --no-deps -r requirements-client.lock
	touch $@

serve: $(VENV)/.stamp-run
	$(BIN)/python -m app.server --host $(HOST) --port $(PORT)

# The type check of core/ ([tool.mypy]), the suite derandomised (hypothesis' ci profile: repeatable), then the property tests again on
# fresh random examples with no example database, so a test that passes only on the seeds seen
# so far fails here (tests/conftest.py describes the profiles). PYTEST_ARGS restrict both runs;
# pytest's "no tests collected" (5) in the second is not a failure.
test: $(VENV)/.stamp-test
	$(BIN)/python -m mypy
	$(BIN)/python -m pytest --hypothesis-profile=ci $(PYTEST_ARGS)
	$(MAKE) --no-print-directory test-random HYPOTHESIS_SEED=$(HYPOTHESIS_SEED)

test-random: $(VENV)/.stamp-test
	@echo "property tests on random examples, --hypothesis-seed=$(HYPOTHESIS_SEED)"
	$(BIN)/python -m pytest -p no:cacheprovider $(PYTEST_ARGS) -m property --hypothesis-profile=random \
		--hypothesis-seed=$(HYPOTHESIS_SEED) \
		|| { rc=$$?; [ $$rc -eq 5 ] && exit 0; \
		     echo "random property run failed: replay with make test-random HYPOTHESIS_SEED=$(HYPOTHESIS_SEED)"; exit $$rc; }

# The fast subset again with numpy's runtime CPU dispatch narrowed to its baseline: every dispatched
# feature this machine has (numpy's __cpu_dispatch__ that __cpu_features__ finds here, computed now)
# goes into NPY_DISABLE_CPU_FEATURES, so numpy runs the loops a machine without them runs, and a test
# that holds only on one instruction set's last bit fails here (docs/operations.md). .ci/run runs it
# after `make test`. Nothing to narrow (a baseline-only machine): the run would repeat `make test`'s.
NPY_DISPATCHED_HERE = from numpy._core._multiarray_umath import __cpu_dispatch__ as d, __cpu_features__ as f; \
	print(" ".join(x for x in d if f.get(x)))
NPY_NARROWED_CHECK = from numpy._core._multiarray_umath import __cpu_dispatch__ as d, __cpu_features__ as f; \
	on = [x for x in d if f.get(x)]; assert not on, f"still dispatched: {on}"
test-narrow: $(VENV)/.stamp-test
	@features="$$($(BIN)/python -c '$(NPY_DISPATCHED_HERE)')"; \
	if [ -z "$$features" ]; then echo "numpy dispatches nothing beyond its baseline here: no narrowed run"; exit 0; fi; \
	echo "fast tests with NPY_DISABLE_CPU_FEATURES=\"$$features\""; \
	export NPY_DISABLE_CPU_FEATURES="$$features"; \
	$(BIN)/python -c '$(NPY_NARROWED_CHECK)' && \
	$(BIN)/python -m pytest -p no:cacheprovider --hypothesis-profile=ci -m "not slow" $(PYTEST_ARGS)

openapi: $(VENV)/.stamp-run
	$(BIN)/python -m app.openapi

# A Python client generated from the committed spec (docs/clients.md), written to CLIENT_DIR/gg_attitude_client.
CLIENT_DIR ?= build/python-client
client: $(VENV)/.stamp-test
	$(BIN)/python -m openapi_python_client generate --path openapi/openapi.json --meta none \
		--config clients/python/openapi-python-client.yaml --output-path $(CLIENT_DIR)/gg_attitude_client --overwrite

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis
