# Vizmo Web: `make run` installs what the app needs and starts it; `make test` runs every test.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-$(shell cat backend/pyproject.toml | sha1sum | cut -c1-12)
DATA ?= data
SCHEMA := shared-schema

.PHONY: install system-deps system-deps-run frontend-build frontend-check run test lint typecheck \
	pytest schema schema-check bench fuzz contract clean

$(STAMP): backend/pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV) || \
	  (apt-get update && apt-get install -y python3-venv && $(PYTHON) -m venv $(VENV))
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e 'backend[dev]'
	rm -f $(VENV)/.installed-* && touch $@

install: $(STAMP)

# Debian packages, a no-op when they are present: Chromium (with a font) for the server-side
# snapshot renderer and the browser tests (launched as /usr/bin/chromium, never a downloaded
# browser), and for the tests also the servers they start for real (tests/servers.py):
# PostgreSQL, Redis. The tests start private servers on free ports and never use the packages'
# own services, so those are kept from starting during the install (a policy-rc.d that says
# no, as in Docker builds, added only for the install when the machine has none): starting
# them fails without an init system or with port 5432 taken, and that would fail the install.
SUDO := $(if $(filter 0,$(shell id -u)),,sudo)
NO_SERVICES := /usr/sbin/policy-rc.d
BROWSER_CHECKS := \
	test -x /usr/bin/chromium || missing="$$missing chromium"; \
	find /usr/share/fonts -type f \( -name '*.ttf' -o -name '*.otf' \) -print -quit 2>/dev/null \
	  | grep -q . || missing="$$missing fonts-dejavu-core";
SERVER_CHECKS := \
	ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1 || missing="$$missing postgresql"; \
	command -v redis-server >/dev/null 2>&1 || missing="$$missing redis-server";

# $(call apt_install,CHECKS): apt-get install the packages that the shell CHECKS (each one
# `test || missing="$$missing PACKAGE";`) find missing.
define apt_install
	@missing=""; \
	$(1) \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  added=""; \
	  if [ ! -e $(NO_SERVICES) ]; then \
	    printf '#!/bin/sh\nexit 101\n' | $(SUDO) tee $(NO_SERVICES) >/dev/null && \
	      $(SUDO) chmod 755 $(NO_SERVICES) && added=1; \
	  fi; \
	  $(SUDO) apt-get update && \
	    $(SUDO) env DEBIAN_FRONTEND=noninteractive \
	      apt-get install -y --no-install-recommends $$missing; \
	  status=$$?; \
	  if [ -n "$$added" ]; then $(SUDO) rm -f $(NO_SERVICES); fi; \
	  exit $$status; \
	fi
endef

system-deps-run:
	$(call apt_install,$(BROWSER_CHECKS))

system-deps:
	$(call apt_install,$(SERVER_CHECKS) $(BROWSER_CHECKS))

# The web app (frontend/, vite + TypeScript): npm installs what its package-lock.json pins,
# once per lock (a stamp); the build (frontend/dist/) is remade whenever a source, the lock or
# the shared TypeScript types changed. `vizmo serve` serves it (VIZMO_FRONTEND names another).
FRONTEND := frontend
FRONTEND_STAMP := $(FRONTEND)/node_modules/.installed-$(shell sha1sum $(FRONTEND)/package-lock.json 2>/dev/null | cut -c1-12)
FRONTEND_SOURCES := $(shell find $(FRONTEND)/src -type f 2>/dev/null) \
	$(wildcard $(FRONTEND)/*.html $(FRONTEND)/tsconfig*.json $(SCHEMA)/ts/*.ts $(SCHEMA)/buffers.json) \
	$(FRONTEND)/vite.config.ts $(FRONTEND)/package.json $(FRONTEND)/package-lock.json

$(FRONTEND_STAMP): $(FRONTEND)/package.json $(FRONTEND)/package-lock.json
	cd $(FRONTEND) && npm ci --no-audit --no-fund
	rm -f $(FRONTEND)/node_modules/.installed-* && touch $@

$(FRONTEND)/dist/index.html: $(FRONTEND_STAMP) $(FRONTEND_SOURCES)
	cd $(FRONTEND) && npm run build

frontend-build: $(FRONTEND)/dist/index.html

# Types (tsc), formatting (prettier) and unit tests (vitest) of the web app.
frontend-check: $(FRONTEND_STAMP)
	cd $(FRONTEND) && npm run --silent typecheck && npm run --silent format-check && npm run --silent test

# The app on http://127.0.0.1:8000 with the embedded default: SQLite in $(DATA)/, no other
# service. The first start creates the user admin (password: VIZMO_ADMIN_PASSWORD, or a random
# one printed once) and the demo workspaces.
HOST ?= 127.0.0.1
PORT ?= 8000
run: install frontend-build system-deps-run
	$(BIN)/vizmo serve --host $(HOST) --port $(PORT) --data $(DATA)

lint: install
	$(BIN)/ruff check backend tests bench examples
	$(BIN)/ruff format --check backend tests bench examples

typecheck: install
	$(BIN)/mypy

# The browser tests load the built web app.
pytest: install system-deps frontend-build
	$(BIN)/pytest -n auto

test: lint typecheck frontend-check pytest schema-check

bench: install
	for script in bench/bench_*.py; do echo "== $$script"; $(BIN)/python $$script || exit 1; done

fuzz: install
	$(BIN)/python bench/fuzz_readers.py

# The long run of the API contract test: 200 generated requests per operation.
contract: install
	VIZMO_CONTRACT_EXAMPLES=200 $(BIN)/pytest -p no:xdist tests/test_api_contract.py

# shared-schema/ (see its README): files generated from the pydantic models, then the
# TypeScript types generated from its openapi.json. npm installs only the tools pinned by its
# package-lock.json, once per lock (a stamp), and runs no install scripts.
NPM_STAMP := $(SCHEMA)/node_modules/.installed-$(shell sha1sum $(SCHEMA)/package-lock.json 2>/dev/null | cut -c1-12)
NODE_BIN := $(SCHEMA)/node_modules/.bin

$(NPM_STAMP): $(SCHEMA)/package.json $(SCHEMA)/package-lock.json
	cd $(SCHEMA) && npm ci --no-audit --no-fund --ignore-scripts
	rm -f $(SCHEMA)/node_modules/.installed-* && touch $@

schema: install $(NPM_STAMP)
	$(BIN)/python -m vizmo.api.schema_export $(SCHEMA)
	$(NODE_BIN)/openapi-typescript $(SCHEMA)/openapi.json --output $(SCHEMA)/ts/api.d.ts
	$(NODE_BIN)/tsc --noEmit -p $(SCHEMA)

# Regenerates into a temporary folder and compares; then type-checks the TypeScript.
schema-check: install $(NPM_STAMP)
	@fresh=$$(mktemp -d) && trap 'rm -rf "$$fresh"' EXIT && \
	$(BIN)/python -m vizmo.api.schema_export "$$fresh/out" >/dev/null && \
	{ $(NODE_BIN)/openapi-typescript "$$fresh/out/openapi.json" --output "$$fresh/out/ts/api.d.ts" \
	    >"$$fresh/log" 2>&1 || { cat "$$fresh/log" >&2; exit 1; }; } && \
	stale=$$(cd "$$fresh/out" && find . -type f | sort | while read -r file; do \
	  cmp -s "$$file" "$(CURDIR)/$(SCHEMA)/$$file" || echo "$${file#./}"; done) && \
	if [ -n "$$stale" ]; then \
	  echo "shared-schema is stale: run make schema (differing:" $$stale")" >&2; exit 1; \
	fi
	$(NODE_BIN)/tsc --noEmit -p $(SCHEMA)
	@echo "shared-schema is fresh"

clean:
	rm -rf $(VENV) .mypy_cache .ruff_cache .pytest_cache .hypothesis $(SCHEMA)/node_modules \
	  $(FRONTEND)/node_modules $(FRONTEND)/dist
