# One entry point for set-up, the main job and the tests. Each target installs what is missing
# (pip's cmake >= 3.26 for the vendored HDF5, the Python readers, h5dump, a font for the figures)
# before calling cargo.

SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
export PATH := $(abspath $(VENV))/bin:$(PATH)
CARGO ?= cargo
# The main job: hydraulic fracturing of unconsolidated sand (thesis chapter 6).
PIPELINE ?= pipelines/hydrofrac_sand.yaml

.PHONY: all setup setup-build setup-test build run test bench clean

all: build

$(VENV)/.build-ok:
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet 'cmake>=3.26'
	touch $@

$(VENV)/.test-ok: $(VENV)/.build-ok requirements-test.txt
	$(PY) -m pip install --quiet -r requirements-test.txt
	@command -v h5dump >/dev/null 2>&1 || { \
	  (apt-get update -qq && apt-get install -y -qq hdf5-tools) >/dev/null 2>&1 || \
	  echo "warning: could not install h5dump (apt hdf5-tools); its round-trip test will fail"; }
	@test -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf || { \
	  (apt-get update -qq && apt-get install -y -qq fonts-dejavu-core) >/dev/null 2>&1 || \
	  echo "warning: could not install fonts-dejavu-core; analysis figures (and their test) need a font"; }
	touch $@

# Foxglove's published JSON schemas (npm package @foxglove/schemas), one file per message type, for
# validating run.mcap in the tests.
FOXGLOVE_SCHEMAS := $(VENV)/foxglove-schemas
$(VENV)/.foxglove-ok: $(VENV)/.build-ok
	rm -rf $(VENV)/foxglove && mkdir -p $(VENV)/foxglove
	cd $(VENV)/foxglove && npm pack --silent @foxglove/schemas@2.1.0 >/dev/null && tar xzf foxglove-schemas-2.1.0.tgz
	node -e 'const s = require(process.argv[1]); const fs = require("fs"); fs.mkdirSync(process.argv[2], {recursive: true}); for (const [k, v] of Object.entries(s)) fs.writeFileSync(process.argv[2] + "/" + k + ".json", JSON.stringify(v, null, 1));' \
	  $(abspath $(VENV))/foxglove/package/dist/jsonschema/index.js $(abspath $(FOXGLOVE_SCHEMAS))
	touch $@

setup-build: $(VENV)/.build-ok
setup-test: $(VENV)/.test-ok $(VENV)/.foxglove-ok

build: setup-build
	$(CARGO) build --release

# The main job, on the pipeline's embedded defaults.
run: build
	$(CARGO) run --release --quiet -- run $(PIPELINE)

test: setup-test
	$(CARGO) build --release
	DEMPIPE_PYTHON=$(abspath $(PY)) DEMPIPE_FOXGLOVE_SCHEMAS=$(abspath $(FOXGLOVE_SCHEMAS)) $(CARGO) test --release

bench: build
	bash benches/run_benches.sh

clean:
	$(CARGO) clean
