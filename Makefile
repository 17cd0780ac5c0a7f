# make test   — create .venv, install the project with its test tools, run the tests
# make demo   — create .venv, install the project, run the Lack table end to end
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: test demo bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest tests

demo: $(STAMP)
	$(BIN)/python -m ikeabot.demo

bench: $(STAMP)
	$(BIN)/python benchmarks/frontend.py
	$(BIN)/python benchmarks/planner.py
	$(BIN)/python benchmarks/ikea_furniture.py
	$(BIN)/python benchmarks/lsp.py

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .hypothesis
