# Two commands for a new user: `make validate` and `make test`.
# Both create .venv/ at the repo root and install the pinned stack into it when needed.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
JOBS ?= 2

.PHONY: venv test validate lint typecheck bench fuzz clean

$(STAMP): pyproject.toml constraints.txt
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt -e '.[all]'
	@touch $(STAMP)

venv: $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check splinecad validation tests benchmarks examples

typecheck: $(STAMP)
	$(BIN)/mypy

test: $(STAMP) lint typecheck
	$(BIN)/python -m pytest -n $(JOBS) $(PYTEST_ARGS)

validate: $(STAMP)
	$(BIN)/splinecad validate $(VALIDATE_ARGS)

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

# the fuzz suite (validation/fuzz): 100000 inputs on $(JOBS) workers, report in fuzz-report/
FUZZ_ARGS ?= --inputs 100000 --jobs $(JOBS) --out fuzz-report
fuzz: $(STAMP)
	$(BIN)/python -m splinecad.validation.fuzz $(FUZZ_ARGS)

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .hypothesis
