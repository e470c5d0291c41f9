# floodcrowd: two commands set everything up on a fresh machine.
#   make demo   build everything, run the flagship scenario, print a summary
#   make test   build everything, run every test (Rust core + Python)
# Stamps make a second run skip what has not changed.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(VENV)/bin/pip
RUST_SRC := $(shell find crates -name '*.rs' -o -name Cargo.toml) Cargo.toml $(wildcard Cargo.lock) pyproject.toml

VIEWER_SRC := $(wildcard viewer/src/*.ts) viewer/index.html viewer/vite.config.ts viewer/tsconfig.json

.PHONY: all demo test test-rust test-python lint build venv clean bench viewer

all: build

$(VENV)/.deps: requirements-dev.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip
	$(PIP) install --quiet -r requirements-dev.txt
	touch $@

venv: $(VENV)/.deps

# the extension module, built in release mode by maturin into the venv
$(VENV)/.ext: $(VENV)/.deps $(RUST_SRC)
	VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/maturin develop --release --quiet
	touch $@

# the web viewer (TypeScript + three.js, built by vite into the package: python/floodcrowd/viewer_dist)
viewer/node_modules/.stamp: viewer/package.json viewer/package-lock.json
	cd viewer && npm ci --no-audit --no-fund --silent
	touch $@

VIEWER_DIST := python/floodcrowd/viewer_dist/index.html

$(VIEWER_DIST): viewer/node_modules/.stamp $(VIEWER_SRC)
	cd viewer && npm run --silent build

viewer: $(VIEWER_DIST)

build: $(VENV)/.ext viewer

demo: build
	$(VENV)/bin/floodcrowd demo

test-rust:
	cargo test --release --workspace --exclude floodcrowd-py

test-python: build
	tools/ensure-chromium.sh
	# the committed stubs of the native module match it (regenerate: tools/gen_stubs.py)
	$(PY) -m mypy.stubtest floodcrowd._floodcrowd
	$(PY) -m pytest -q tests

# formatting and lints: rustfmt, clippy (warnings are errors), ruff
lint: $(VENV)/.deps
	cargo fmt --all --check
	cargo clippy --workspace --release --all-targets --quiet -- -D warnings
	$(VENV)/bin/ruff check python tests benchmarks tools
	$(VENV)/bin/ruff format --check --quiet python tests benchmarks tools

test: lint test-rust test-python

bench: build
	$(PY) benchmarks/sph_vs_splishsplash.py

clean:
	rm -rf target $(VENV) runs viewer/node_modules viewer/dist python/floodcrowd/viewer_dist
