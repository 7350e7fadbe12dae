# sarpath: `make demo` flies the built-in demo scene, `make test` runs every test.
# Both create .venv (Python >= 3.11) and install the package when needed.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.sarpath-installed
RUST_SOURCES := $(shell find crates -name '*.rs' -o -name Cargo.toml) Cargo.toml
OUT    ?= out/demo

.PHONY: demo test test-rust test-python bench install clean

install: $(STAMP)

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): $(PY) pyproject.toml $(RUST_SOURCES)
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

demo: $(STAMP)
	$(VENV)/bin/sarpath run demo --planner prm --seed 1 --out $(OUT)

test: test-rust test-python

test-rust:
	cargo test --release --workspace --exclude sarpath-py

test-python: $(STAMP)
	$(PY) -m pytest

bench: $(STAMP)
	$(PY) benchmarks/bench_planners.py

clean:
	rm -rf $(VENV) target out
