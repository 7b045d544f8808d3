# Two commands set up a fresh machine: `make demo` and `make test`. Each creates .venv if
# missing and (re)installs the package when pyproject.toml or constraints.txt changes, with the
# versions pinned in constraints.txt (`make test-latest`: the newest releases, in .venv-latest).
PYTHON ?= python3
# pytest-xdist workers: the 2 cores of the project's machines (make test TEST_WORKERS=0 runs serially)
TEST_WORKERS ?= 2
VENV   ?= .venv
BIN    := $(VENV)/bin
CONSTRAINTS ?= constraints.txt
DEMO_OUT ?= out/demo
# The numerics-heavy tests that `make test-numerics` runs again on other numerical code paths
# (about 3 minutes on 2 cores), less the slowest ones where those paths matter least: the 3D
# mode enumerations (7-30 s each; Clarabel, with its own linear algebra, does the work) and the
# bench's Dask and command-line plumbing.
NUMERICS_TESTS ?= tests/test_properties.py tests/test_closed_form.py tests/test_bench.py tests/test_pre_liftoff.py \
                  tests/test_fast_path.py tests/test_batched.py tests/test_mode_rows.py
NUMERICS_DESELECT ?= tests/test_friction.py::test_3d_pushed_box_translates_below_and_tips_above_w_over_2mu \
                     tests/test_friction.py::test_3d_block_on_incline_sticks_iff_mu_at_least_tan_alpha \
                     tests/test_friction.py::test_3d_friction_with_polyhedral_cones_is_lps_an_lp_solver_takes \
                     tests/test_friction.py::test_3d_friction_results_are_invariant_under_rigid_motions \
                     tests/test_friction.py::test_ipopt_from_several_starts_finds_no_lower_feasible_power_than_the_enumeration \
                     tests/test_bench.py::test_the_dask_executor_produces_the_local_executors_records \
                     tests/test_bench.py::test_bench_command_resumes_and_reports
LATEST ?= .venv-latest

.PHONY: demo test test-numerics test-latest lint bench clean install install-dev

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed: pyproject.toml $(CONSTRAINTS) | $(BIN)/python
	$(BIN)/python -m pip install --quiet -c $(CONSTRAINTS) -e '.[all]'
	touch $@

$(VENV)/.installed-dev: pyproject.toml $(CONSTRAINTS) $(VENV)/.installed
	$(BIN)/python -m pip install --quiet -c $(CONSTRAINTS) -e '.[all,dev]'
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
	$(BIN)/python -m pytest --nbmake -n $(TEST_WORKERS) tests notebooks

## docs: the documentation site in docs/_build/html (index.html), warnings as errors: the user guide,
## the API and CLI references, the tables generated from the registries, and the five notebooks
## executed (myst-nb; cached in docs/_build/.jupyter_cache, so an unchanged notebook runs once)
.PHONY: docs
# parallel reading: two notebooks execute at once (a clean build took 4 min 32 s with -j 2 against
# 6 min 11 s serially on 2026-12-17, 2 cores at load 7-8)
DOCS_JOBS ?= auto
# myst-nb's execution mode: cache (execute each changed notebook once), force, or off (show the
# notebooks without outputs: CI, where `make test` has just executed them with nbmake)
NB_EXECUTION ?= cache
$(VENV)/.installed-docs: pyproject.toml $(CONSTRAINTS) $(VENV)/.installed-dev
	$(BIN)/python -m pip install --quiet -c $(CONSTRAINTS) -e '.[all,dev,docs]'
	touch $@

docs: $(VENV)/.installed-docs
	GRASP_OPT_NB_EXECUTION=$(NB_EXECUTION) $(BIN)/sphinx-build -W --keep-going -j $(DOCS_JOBS) -b html docs docs/_build/html
	@echo "docs: docs/_build/html/index.html"

## test-numerics: NUMERICS_TESTS again with numpy's baseline SIMD kernels and an older OpenBLAS
## kernel set (.ci/numerics_env.py), so a test that holds only for this machine's rounding fails here
test-numerics: $(VENV)/.installed-dev
	@vars="$$($(BIN)/python .ci/numerics_env.py)" && echo "numerics pass under:" $$vars && \
	env $$vars OPENBLAS_VERBOSE=2 $(BIN)/python -c "import numpy, scipy.linalg" && \
	env $$vars $(BIN)/python -m pytest -q -p no:cacheprovider -n $(TEST_WORKERS) $(NUMERICS_TESTS) $(addprefix --deselect ,$(NUMERICS_DESELECT))

## test-latest: every test and notebook against the newest releases that pyproject.toml allows
## (no constraints.txt), in a separate venv $(LATEST), upgraded on every run
test-latest:
	test -x $(LATEST)/bin/python || $(PYTHON) -m venv $(LATEST)
	$(LATEST)/bin/python -m pip install --quiet --upgrade pip
	$(LATEST)/bin/python -m pip install --quiet --upgrade --upgrade-strategy eager -e '.[all,dev]'
	$(LATEST)/bin/python -m pip freeze --exclude-editable > $(LATEST)/versions.txt
	@echo "testing against the versions in $(LATEST)/versions.txt"
	$(LATEST)/bin/python -m pytest --nbmake tests notebooks

lint: $(VENV)/.installed-dev
	$(BIN)/ruff check .

bench: $(VENV)/.installed
	$(BIN)/python benchmarks/resolve_vs_rebuild.py

## bench-docs: re-render the docs' benchmark tables (docs/tables/*.md) from the stored records that are
## present (benchmarks/results/*.jsonl, out/bench-quick/results.jsonl); the others are kept as they are
.PHONY: bench-docs
bench-docs: $(VENV)/.installed
	$(BIN)/python benchmarks/docs_tables.py

clean:
	rm -rf $(VENV) $(LATEST) out build *.egg-info .pytest_cache .hypothesis
