# Two entry points on a fresh machine: `make run` (dashboard) and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test test-fast lint docs bench clean

$(STAMP): requirements.lock pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r requirements.lock
	$(PY) -m pip install -q --no-deps -e .
	touch $(STAMP)

run: $(STAMP)
	$(PY) app/serve.py --server.headless true --server.port $${PORT:-8501}

test: $(STAMP)
	$(PY) -m pytest tests

# everything but the slow tests (document regeneration, served pages, database and browser)
test-fast: $(STAMP)
	$(PY) -m pytest tests -m "not slow"

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

# regenerate every generated document in docs/
docs: $(STAMP)
	$(PY) -m designspace.cli reproduce --write-doc docs/reproduction.md
	$(PY) -m designspace.cli ride-report --write-doc docs/ride.md
	$(PY) -m designspace.cli identify-report --write-doc docs/identification.md
	$(PY) -m designspace.cli search-report --write-doc docs/search.md
	$(PY) -m designspace.cli emps-report --write-doc docs/emps.md
	$(PY) -m designspace.cli design-ride-report --write-doc docs/design_ride.md

bench: $(STAMP)
	$(PY) benchmarks/bench_evaluate.py
	$(PY) benchmarks/bench_ride.py
	$(PY) benchmarks/bench_identify.py
	$(PY) benchmarks/bench_search.py
	$(PY) benchmarks/bench_stress.py
	$(PY) benchmarks/bench_browser.py
	$(PY) benchmarks/bench_comfort.py

clean:
	rm -rf $(VENV)
