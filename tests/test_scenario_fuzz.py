"""The scenario-file fuzz as a hypothesis test generator (tests/strategies.py: ``scenario_files``,
whose catalogue lives with the benchmark ``benchmarks/input_fuzz.py``).

Random files, valid, at a documented limit, or malformed by construction (wrong types, duplicate
keys, deep nesting, huge or non-finite numbers, missing or extra fields, empty, random bytes, cut
short), in TOML and JSON:

* the loaders (``load_scenario``, ``load_regions_scenario``, ``load_plan_scenario``) return a
  scene or raise one ScenarioError — never another exception; a bad file is always refused and a
  valid one never is;
* ``grasp-opt motion FILE --json`` and ``grasp-opt regions FILE --json`` (in-process, for speed)
  exit 0, 1 or 2 — never a traceback; 2 with one error line for a bad file, never 2 for a valid one.

The benchmark runs the same catalogue (and special paths, limits and flags) through subprocesses;
the last test runs a few of its cases to check the script and its resuming.
"""

from __future__ import annotations

import contextlib
import io
import json
import tempfile
from pathlib import Path

from helpers import examples
from hypothesis import given, settings
from strategies import _input_fuzz, scenario_files

from grasp_opt.cli import main
from grasp_opt.errors import ScenarioError
from grasp_opt.liftability.scenario import load_regions_scenario
from grasp_opt.planning.scenario import load_plan_scenario
from grasp_opt.scenario import load_scenario

LOADERS = {"motion": load_scenario, "regions": load_regions_scenario, "plan": load_plan_scenario}


def _describe(case) -> str:
    return f"{case.command} {case.family} ({case.mutation}) {case.suffix}: {case.data[:300]!r}"


@settings(max_examples=examples(6))
@given(case=scenario_files())
def test_a_scenario_file_loads_or_raises_one_scenario_error(case):
    with tempfile.TemporaryDirectory() as folder:
        path = case.write(Path(folder))
        try:
            LOADERS[case.command](path)
        except ScenarioError as exc:  # any other exception fails the test with its traceback
            assert case.bad is not False, f"a valid file refused: {_describe(case)}: {exc}"
            message = str(exc)
            assert exc.field and exc.fix and "\n" not in message and len(message) < 1000, message
        else:
            assert case.bad is not True, f"silently accepted: {_describe(case)}"


@settings(max_examples=examples(2))
@given(case=scenario_files(commands=("motion", "regions"), families=(*_input_fuzz().FILE_FAMILIES, "flags"), three_d=False))
def test_the_commands_exit_0_1_or_2_and_never_print_a_traceback(case):
    with tempfile.TemporaryDirectory() as folder:
        path = case.write(Path(folder))
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(case.argv(path) + ([] if "--json" in case.flags or case.command != "motion" else ["--json"]))
            except SystemExit as exc:  # argparse: a bad flag
                code = exc.code
    assert code in (0, 1, 2), f"exit {code}: {_describe(case)}\n{err.getvalue()}"
    assert "Traceback" not in err.getvalue()
    if case.bad is True:
        assert code == 2, f"silently accepted (exit {code}): {_describe(case)}"
        errors = [line for line in err.getvalue().splitlines() if line.startswith("grasp-opt: error:")]
        json_errors = [line for line in out.getvalue().splitlines() if line.startswith("{") and '"error"' in line]
        assert len(errors) + len(json_errors) == 1, (out.getvalue(), err.getvalue())
        if json_errors:
            assert set(json.loads(json_errors[0])) == {"file", "error"}
    elif case.bad is False:
        assert code in (0, 1), f"a valid input refused: {_describe(case)}\n{out.getvalue()}{err.getvalue()}"


def test_the_benchmark_script_runs_classifies_and_resumes(tmp_path: Path):
    fuzz = _input_fuzz()
    out = tmp_path / "fuzz.jsonl"
    argv = ["--cases", "3", "--families", "empty", "duplicate", "--commands", "motion", "--out", str(out), "--no-progress",
            "--timeout", "120", "--report", str(tmp_path / "fuzz.md")]
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer), contextlib.redirect_stderr(io.StringIO()):
        assert fuzz.main(argv) == 0
    records = [json.loads(line) for line in out.read_text().splitlines()]
    assert [r["index"] for r in records] == [0, 1, 2]
    assert {r["outcome"] for r in records} == {"clean_error"} and all(r["exit"] == 2 for r in records)
    assert "| clean_error | 3 |" in (tmp_path / "fuzz.md").read_text()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(buffer):
        assert fuzz.main(argv) == 0  # everything is there: nothing runs again
    assert "3 finished case(s) found" in buffer.getvalue() and len(out.read_text().splitlines()) == 3


def test_the_outcomes_are_classified_from_the_exit_code_and_the_expectation():
    fuzz = _input_fuzz()
    bad, valid, unknown = (fuzz.Case("motion", "x", "", bad=b) for b in (True, False, None))
    assert fuzz.classify(bad, 2, "") == "clean_error" and fuzz.classify(bad, 0, "") == "silent_acceptance"
    assert fuzz.classify(bad, 1, "") == "exit_1_bad_input" and fuzz.classify(valid, 2, "") == "refused_valid"
    assert fuzz.classify(valid, 1, "") == "exit_1" and fuzz.classify(unknown, 2, "") == "clean_error"
    assert fuzz.classify(valid, 0, "Traceback (most recent call last):\n") == "traceback"
    assert fuzz.classify(unknown, None, "") == "hang" and fuzz.classify(valid, -9, "") == "traceback"
