# Vizmo Web: `make run` installs what the app needs and starts it; `make test` runs every test.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-$(shell cat backend/pyproject.toml | sha1sum | cut -c1-12)
DATA ?= data

.PHONY: install run test lint typecheck pytest bench fuzz clean

$(STAMP): backend/pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV) || \
	  (apt-get update && apt-get install -y python3-venv && $(PYTHON) -m venv $(VENV))
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e 'backend[dev]'
	rm -f $(VENV)/.installed-* && touch $@

install: $(STAMP)

run: install
	$(BIN)/vizmo demo $(DATA)/demo
	$(BIN)/vizmo info $(DATA)/demo/*/*.env $(DATA)/demo/*/*.query $(DATA)/demo/*/*.g
	$(BIN)/vizmo check $(DATA)/demo/narrow/narrow.env --query $(DATA)/demo/narrow/narrow.query

lint: install
	$(BIN)/ruff check backend tests bench
	$(BIN)/ruff format --check backend tests bench

typecheck: install
	$(BIN)/mypy

pytest: install
	$(BIN)/pytest -n auto

test: lint typecheck pytest

bench: install
	for script in bench/bench_*.py; do echo "== $$script"; $(BIN)/python $$script || exit 1; done

fuzz: install
	$(BIN)/python bench/fuzz_readers.py

clean:
	rm -rf $(VENV) .mypy_cache .ruff_cache .pytest_cache .hypothesis
