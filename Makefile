# floodcrowd: two commands set everything up on a fresh machine.
#   make demo   build everything, run the flagship scenario, print a summary
#   make test   build everything, run every test (Rust core + Python)
# Stamps make a second run skip what has not changed.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(VENV)/bin/pip
RUST_SRC := $(shell find crates -name '*.rs' -o -name Cargo.toml) Cargo.toml $(wildcard Cargo.lock) pyproject.toml

.PHONY: all demo test test-rust test-python build venv clean bench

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

build: $(VENV)/.ext

demo: build
	$(VENV)/bin/floodcrowd demo

test-rust:
	cargo test --release --workspace --exclude floodcrowd-py

test-python: build
	$(PY) -m pytest -q tests

test: test-rust test-python

bench: build
	$(PY) benchmarks/sph_vs_splishsplash.py

clean:
	rm -rf target $(VENV) runs
