# The two commands the README starts with: `make demo` and `make test`.
# Each creates (or reuses) .venv and installs what is needed, system packages included.
VENV := .venv
BIN := $(VENV)/bin

.PHONY: setup demo test lint bench
$(VENV)/.installed: pyproject.toml scripts/setup.sh scripts/ros_setup.sh
	bash scripts/setup.sh

setup: $(VENV)/.installed

demo: $(VENV)/.installed
	$(BIN)/tampbt demo

test: $(VENV)/.installed
	PYTHONHASHSEED=0 $(BIN)/python -m pytest -n 2 --dist loadgroup

lint: $(VENV)/.installed
	$(BIN)/ruff check .
	$(BIN)/mypy
	$(BIN)/lint-imports

bench: $(VENV)/.installed
	for b in bench/*.py; do $(BIN)/python $$b || exit 1; done
