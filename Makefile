# Two entry points on a fresh machine: `make run` (dashboard) and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test bench reproduce-docs clean

$(STAMP): requirements.lock pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r requirements.lock
	$(PY) -m pip install -q --no-deps -e .
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/streamlit run app/Home.py --server.headless true --server.port $${PORT:-8501}

test: $(STAMP)
	$(PY) -m pytest tests

bench: $(STAMP)
	$(PY) benchmarks/bench_evaluate.py
	$(PY) benchmarks/bench_ride.py
	$(PY) benchmarks/bench_identify.py

reproduce-docs: $(STAMP)
	$(PY) -m designspace.cli reproduce --write-doc docs/reproduction.md

clean:
	rm -rf $(VENV)
