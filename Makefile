# sarpath: `make demo` flies the built-in demo scene, `make test` runs every test.
# Both create .venv (Python >= 3.11) and install the package when needed.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.sarpath-installed
RUST_SOURCES := $(shell find crates -name '*.rs' -o -name Cargo.toml) Cargo.toml
OUT    ?= out/demo
# the thesis comparison: every thesis scene x planner, SEEDS seeds, on the map built in flight
SCENES ?= window,maze,rescue
SEEDS  ?= 30
JOBS   ?= $(shell nproc 2>/dev/null || echo 2)
# proptest draws its cases from one seed, as hypothesis' are derandomised (tests/conftest.py), so a test run is
# the same on every machine; `PROPTEST_RNG_SEED=$$RANDOM make test-rust` explores new ones
export PROPTEST_RNG_SEED ?= 20261225

.PHONY: plotly-bundle demo test test-fast test-rust test-python bench bench-thesis bench-generalization bench-heldout bench-micro fuzz audit install clean

install: $(STAMP)

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): $(PY) pyproject.toml $(RUST_SOURCES)
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

# the recommended planner flying the demo scene blind: its summary, figures and Rerun replay, then a bench of
# three seeds and its report as one HTML page
demo: $(STAMP)
	$(VENV)/bin/sarpath run demo --map sensor --seed 1 --out $(OUT) --rerun $(OUT)/flight.rrd
	$(VENV)/bin/sarpath bench --scenes demo --planners gprm_route --seeds 3 --map sensor --jobs $(JOBS) \
		--out $(OUT)/bench
	$(VENV)/bin/sarpath report $(OUT)/bench --html $(OUT)/report.html

test: test-rust test-python

# plotly.js with only the traces the HTML report draws, at the version plotly.py writes figures for, into
# python/sarpath/bench/html/plotly-report.min.js (kept in the repository: building it needs Node.js and npm)
plotly-bundle: $(STAMP)
	cd tools/plotly-bundle && npm install --no-audit --no-fund --save-exact \
		plotly.js@$$($(CURDIR)/$(PY) -c 'from plotly.offline import get_plotlyjs_version as v; print(v())') && node build.js

# the tests without the slow ones and the campaigns (time in the README)
test-fast: $(STAMP)
	cargo test --release --workspace --exclude sarpath-py
	$(PY) -m pytest -m "not slow and not campaign"

test-rust:
	cargo test --release --workspace --exclude sarpath-py

test-python: $(STAMP)
	$(PY) -m pytest

bench: $(STAMP)
	$(VENV)/bin/sarpath bench --scenes $(SCENES) --planners prm,gprm,pprm --seeds $(SEEDS) \
		--map sensor --motion linear,stop,smooth --jobs $(JOBS) --out out/bench --report docs/benchmark.md \
		--figures docs/figures/benchmark --ompl-log out/bench/thesis.log

# the thesis' comparison like for like (three set-ups, parameter sweeps, its claims tested) -> docs/thesis-comparison.md
bench-thesis: $(STAMP)
	$(VENV)/bin/sarpath bench --suite thesis --jobs $(JOBS) --out out/thesis --report docs/thesis-comparison.md \
		--figures docs/figures/thesis

# every planner on the generalization suite, true map and map built in flight -> docs/generalization.md
bench-generalization: $(STAMP)
	$(VENV)/bin/sarpath bench --suite generalization --jobs $(JOBS) --out out/generalization \
		--report docs/generalization.md

# the headline: the recommended planner and the peers on worlds nothing was tuned on -> docs/heldout.md
bench-heldout: $(STAMP)
	$(VENV)/bin/sarpath bench --suite heldout --jobs $(JOBS) --out out/heldout --report docs/heldout.md

bench-micro: $(STAMP)
	$(PY) benchmarks/bench_planners.py

# 10,000 mutated scene files, each loaded and flown in a child with time and memory limits
FUZZ_CASES ?= 10000
fuzz: $(STAMP)
	$(PY) tests/fuzz_scenes.py --cases $(FUZZ_CASES) --workers $(JOBS)

# 16,440 flights (generated scenes x planners x seeds, both maps, three lasers; short and whole blind flights, the whole
# ones under each motion), every path judged again
audit: $(STAMP)
	$(VENV)/bin/sarpath bench --suite audit --jobs $(JOBS) --out out/audit

clean:
	rm -rf $(VENV) target out
