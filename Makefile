# Two commands set up a fresh machine: `make demo` and `make test`. Each creates .venv if
# missing and (re)installs the package when pyproject.toml changes.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
DEMO_OUT ?= out/demo

.PHONY: demo test lint bench clean install install-dev

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[all]'
	touch $@

$(VENV)/.installed-dev: pyproject.toml $(VENV)/.installed
	$(BIN)/python -m pip install --quiet -e '.[all,dev]'
	touch $@

install: $(VENV)/.installed
install-dev: $(VENV)/.installed-dev

## demo: the main job on the shipped example — motion from both formulations, JSON and a figure
demo: $(VENV)/.installed
	@mkdir -p $(DEMO_OUT)
	$(BIN)/grasp-opt solvers
	$(BIN)/grasp-opt motion examples/two_finger_lift.toml --plot $(DEMO_OUT)
	$(BIN)/grasp-opt motion examples/*.toml examples/*.json --json > $(DEMO_OUT)/motion.jsonl
	$(BIN)/grasp-opt motion examples/two_finger_lift.toml --formulation force --json > $(DEMO_OUT)/motion_force.jsonl
	$(BIN)/grasp-opt regions examples/regions/three_point.toml --out $(DEMO_OUT)/regions_three_point.png
	$(BIN)/grasp-opt regions examples/regions/three_point.toml --json > $(DEMO_OUT)/regions_three_point.json
	$(BIN)/grasp-opt plan examples/plan/fig18.toml --out $(DEMO_OUT)/plan
	@echo "demo outputs: $(DEMO_OUT)/two_finger_lift.png (figure), $(DEMO_OUT)/motion.jsonl (every example: frictionless velocity LP, or mode enumeration where mu > 0), $(DEMO_OUT)/motion_force.jsonl (force LP), $(DEMO_OUT)/regions_three_point.png and .json (liftability regions), $(DEMO_OUT)/plan/plan.json, keyframes.png, lpp.png and plan.gif (the manipulation plan of Fig. 18's pentagon)"

## test: every test and notebook
test: $(VENV)/.installed-dev
	$(BIN)/python -m pytest --nbmake tests notebooks

lint: $(VENV)/.installed-dev
	$(BIN)/ruff check .

bench: $(VENV)/.installed
	$(BIN)/python benchmarks/resolve_vs_rebuild.py

clean:
	rm -rf $(VENV) out build *.egg-info .pytest_cache .hypothesis
