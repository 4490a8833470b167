# The two commands of the README: `make demo` and `make test`. Both create .venv when it is
# missing and install everything into it; nothing outside the repository is touched.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(BIN)/python setup.py setup.cfg package.xml
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[ros,dev]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/uav-power study --params config/paper_table1.yaml --out out/study
	$(BIN)/uav-power curve --params config/paper_table1.yaml --regime forward \
		--speeds 0:15:0.5 --rotors 4,6,8,10,12 --csv out/forward.csv --plot out/forward.png

test: $(STAMP)
	$(BIN)/python -m pytest -q

lint: $(STAMP)
	$(BIN)/python -m pytest -q -m linter

bench: $(STAMP)
	$(BIN)/python benchmarks/model_throughput.py

clean:
	rm -rf out build install log .pytest_cache
