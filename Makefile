# iropro-baxter: the two commands are `make demo` and `make test`; both set up what they need.
SHELL := /bin/bash
VENV  := .venv
PY    := $(VENV)/bin/python
ENV   := source env.sh &&
PYTEST_ARGS ?=

.PHONY: setup demo lint test test-all bench fuzz sim clean

setup:
	@bash tools/setup.sh

demo: setup
	@$(ENV) $(PY) -m iropro_testbed.demo

# Lint and types (part of `make test`, so CI runs them): ruff on the tree, mypy on the pure core.
lint: setup
	@$(VENV)/bin/ruff check --quiet . && $(VENV)/bin/ruff format --check --quiet . \
	 && $(VENV)/bin/mypy --no-error-summary && echo "lint: ok (ruff check, ruff format --check, mypy iropro_baxter/core)"

# Default suite (slow end-to-end runs are marked `slow` and run by test-all / bench).
# pytest exit code 5 ("no tests collected") is treated as a failure with a message.
test: setup lint
	@$(ENV) $(PY) -m pytest -q -m "not slow" $(PYTEST_ARGS); rc=$$?; \
	 if [ $$rc -eq 5 ]; then echo "make test: pytest collected no tests" >&2; exit 1; fi; exit $$rc

test-all: setup
	@$(ENV) $(PY) -m pytest -q $(PYTEST_ARGS)

# Property-based tests (tests/reliability/test_prop_*.py) with hypothesis' deep profile: thousands
# of random inputs per property instead of make test's bounded, derandomised few; a failure found
# is kept in build/hypothesis and replayed first next time.
fuzz: setup
	@$(ENV) HYPOTHESIS_PROFILE=deep $(PY) -m pytest -q tests/reliability/test_prop_*.py $(PYTEST_ARGS)

bench: setup
	@$(ENV) for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

# Just the simulator on a private roscore, for poking at it with rostopic (see README).
sim: setup
	@$(ENV) roslaunch iropro_baxter sim.launch

clean:
	rm -rf build .stamps .pytest_cache
