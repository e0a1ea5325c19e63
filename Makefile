# The two commands of the README:  make demo  and  make test.
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-$(shell cat pyproject.toml constraints.txt | cksum | cut -d' ' -f1)

.PHONY: prereqs setup demo test bench docs-schema clean

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -c constraints.txt -e ".[dev]"
	rm -f $(VENV)/.installed-*
	touch $(STAMP)

setup: $(STAMP)

## prereqs: dot (graphviz) and chromium, checked before anything else: installed where root may use apt-get
## (unless DFC_NO_INSTALL=1), else one line says what to install; a missing C compiler is a warning
prereqs:
	@bash tools/prereqs.sh

## demo: the paper's architecture closed-loop with the simulated Panda (headless), 600 s on the cube (the closed-loop
## test's run: five goals discovered by 167 s, then exploitation from 252 s); a recording (every 100 ms) and a figure
demo: prereqs setup
	mkdir -p out
	$(BIN)/dfc run architectures/curiosity/curiosity.yaml --world panda --object cube \
		--preset architectures/curiosity/presets/baseline.yaml --duration 600s --seed 1 --every 5 --record out/demo.h5
	$(BIN)/dfc plot out/demo.h5 --kind learning -o out/demo.png
	@echo "wrote out/demo.h5 and out/demo.png"

## test: the linter (ruff, its rules in pyproject.toml), then the whole suite (pytest exits non-zero, including 5
## when no test runs)
test: prereqs setup
	$(BIN)/ruff check dfc tests benchmarks sim
	$(BIN)/python -m pytest -n 2 tests

bench: setup
	$(BIN)/python -m pip install --quiet -c constraints.txt -e ".[bench]"
	$(BIN)/python benchmarks/run.py

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis
