# Two commands on a fresh clone (each creates or updates its own virtual environment):
#   make run    the main job: the paper reproduction and the quick leaderboard, into out/
#   make test   the whole test suite
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test bench setup clean mutation

setup: $(STAMP)

# torch's CPU wheel first (a plain torch requirement resolves to a multi-GB CUDA build here),
# then the project with all its extras, editable.
$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "torch==2.13.*"
	$(PY) -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/fsmc-gym reproduce --out out/reproduction
	$(VENV)/bin/fsmc-gym leaderboard --quick --workers 2 --out out/leaderboard

test: $(STAMP)
	$(PY) -m pytest -n 2 -q tests

# Mutation testing of the core (not part of `make test`): the score per module and the wall time (< 30 min
# on 2 cores; results cached in mutants/, survivors explained in tests/MUTANTS.md)
mutation: $(STAMP)
	$(PY) tools/mutation.py

bench: $(STAMP)
	$(PY) benchmarks/bench_env.py

clean:
	rm -rf out .pytest_cache
