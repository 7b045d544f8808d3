"""``grasp-opt plan``: plan the manipulation of an object in a scenario file (paper §3).

    grasp-opt plan SCENARIO [--out DIR] [--json] [--solver NAME] [--validate [--validate-speed M/S]]

The scenario has an ``[object]`` and an optional ``[plan]`` table (:func:`.scenario.load_plan_scenario`).
With ``--out DIR`` it writes ``DIR/plan.json`` (the plan's JSON),
``DIR/keyframes.png``, ``DIR/lpp.png`` and ``DIR/plan.gif`` (:mod:`.plan_output`). It prints a
short summary, or with ``--json`` the plan's JSON (the same as ``DIR/plan.json``) on one line.
``--validate`` replays the plan in MuJoCo (the ``validate`` extra, :mod:`grasp_opt.replay`) and
adds the replay's report: printed after the summary, under ``"replay"`` in the JSON, and as
``DIR/replay.json`` with ``--out``.
Exit codes: 0 a plan was found, 1 none was (the reason is in the output and the files are still
written), 2 a user mistake (one line ``grasp-opt: error: ...``, no traceback).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..errors import GraspOptError, ScenarioError

EXIT_OK, EXIT_NO_PLAN, EXIT_USAGE = 0, 1, 2


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", metavar="SCENARIO", help="TOML or JSON scenario file with an [object] and an optional [plan] table")
    p.add_argument("--out", metavar="DIR", default=None, help="write plan.json, keyframes.png, lpp.png and plan.gif into DIR")
    p.add_argument("--json", action="store_true", help="print the plan's JSON (one line) instead of the summary")
    p.add_argument("--solver", default=None, metavar="NAME", help="solver for the motion and closure LPs (default: the first installed)")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="wall-clock limit of the planner in seconds (default 120; past it the plan fails with the reason)")
    from ..replay.cli import add_arguments as add_validate_arguments

    add_validate_arguments(p)


def run(args: argparse.Namespace) -> int:
    from .._stdio import native_stdout_to_stderr
    from ..solvers import get
    from .scenario import load_plan_scenario

    path = args.scenario
    get(args.solver)  # an unknown or missing solver: one line, exit 2 (grasp_opt.cli.main)
    try:
        scenario = load_plan_scenario(path)
        if args.out is not None:  # checked (and created) before planning: never over the scenario, a folder or a device
            from ..outputs import output_folder
            from ..replay.cli import OUTPUT as REPLAY_OUTPUT
            from .plan_output import OUTPUTS

            output_folder(args.out, "--out", inputs=[path], files=[*OUTPUTS.values(), *([REPLAY_OUTPUT] if args.validate else [])])
        if args.validate:  # without MuJoCo: one line naming the extra, before any planning
            from ..replay._mujoco import require_mujoco

            require_mujoco()
        with native_stdout_to_stderr():
            limit = {} if args.time_limit is None else {"time_limit": args.time_limit}
            plan = scenario.plan(solver=args.solver, **limit)
    except GraspOptError as exc:  # one line on standard error, exit 2 (grasp_opt.cli.main)
        where = "" if isinstance(exc, ScenarioError) and exc.field == str(path) else f"{path}: "
        raise GraspOptError(f"{where}{exc}") from exc
    from ..replay.cli import run_validation, validate

    written = _write(plan, Path(args.out)) if args.out is not None else {}
    if args.json:
        data = plan.as_dict()
        report = validate(plan, args)
        if report is not None:
            data["replay"] = report.as_dict()
        print(json.dumps(data))
    else:
        print(f"{path}: {plan.summary()}")
        if written:
            print("  wrote " + ", ".join(str(p) for p in written.values()))
        for line in run_validation(plan, args):
            print(line)
    return EXIT_OK if plan.success else EXIT_NO_PLAN


def _write(plan, folder: Path) -> dict[str, Path]:
    from .plan_output import OUTPUTS, write_json, write_outputs

    try:
        try:
            import matplotlib  # noqa: F401  (the figures need it)
        except ImportError as exc:
            done = write_json(plan, folder / OUTPUTS["json"])
            raise GraspOptError(f"the figures need matplotlib ({exc}): pip install 'grasp-opt[plot]' ({done} was written)") from exc
        return write_outputs(plan, folder)
    except OSError as exc:
        raise GraspOptError(f"{folder}: cannot be written ({exc.strerror or exc}) — check the folder and permissions") from exc
