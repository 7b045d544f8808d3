"""``grasp-opt plan --validate``: replay the plan just found in MuJoCo and print how closely the
object followed it (:func:`~grasp_opt.replay.replay_plan`).

Wiring (in ``grasp_opt/planning/cli_plan.py``)::

    from ..replay.cli import add_arguments as add_validate_arguments, run_validation
    add_validate_arguments(p)                  # in add_arguments
    for line in run_validation(plan, args):    # in run, after the summary is printed
        print(line)

With ``--out DIR`` the report is also written to ``DIR/replay.json`` (:data:`OUTPUT`; add it to
the files ``output_folder`` may overwrite). With ``--json``: ``report = validate(plan, args)``
and ``data["replay"] = report.as_dict()`` when it is not None, to keep one JSON line.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from ..errors import GraspOptError
from ._mujoco import INSTALL_HINT

#: The file ``--validate`` writes into ``--out DIR``.
OUTPUT = "replay.json"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--validate`` and ``--validate-speed`` to ``grasp-opt plan``'s parser."""
    group = parser.add_argument_group(f"replay in MuJoCo ({INSTALL_HINT})")
    group.add_argument("--validate", action="store_true",
                       help="replay the plan in MuJoCo and report the object's largest deviation from it and whether the final grasp holds")
    group.add_argument("--validate-speed", type=float, default=None, metavar="M/S",
                       help="the replay's hand speed in m/s (default 0.005: quasi-static)")


def validate(plan: Any, args: argparse.Namespace) -> Any:
    """The :class:`~grasp_opt.replay.ReplayReport` of ``plan`` when ``--validate`` was given and
    there is a plan to replay, else None; writes ``replay.json`` into ``args.out`` when it is set.
    Raises :class:`~grasp_opt.GraspOptError` (one line for the command) without MuJoCo or on a
    bad ``--validate-speed``."""
    if not getattr(args, "validate", False) or not getattr(plan, "success", False) or not getattr(plan, "steps", ()):
        return None
    from .replay import replay_plan
    from .settings import ReplaySettings

    speed = getattr(args, "validate_speed", None)
    try:
        settings = ReplaySettings() if speed is None else ReplaySettings(speed=speed)
    except GraspOptError as exc:
        raise GraspOptError(f"--validate-speed: {exc}") from exc
    report = replay_plan(plan, settings, progress=sys.stderr.isatty())
    out = getattr(args, "out", None)
    if out is not None:
        path = Path(out) / OUTPUT
        try:
            path.write_text(json.dumps(report.as_dict(), indent=1) + "\n")
        except OSError as exc:
            raise GraspOptError(f"{path}: cannot be written ({exc.strerror or exc})") from exc
    return report


def run_validation(plan: Any, args: argparse.Namespace) -> list[str]:
    """The lines to print for ``--validate`` (none without it): the replay's summary
    (:meth:`ReplayReport.summary`), or why there is nothing to replay (:func:`validate` does the
    work). With ``--json``, call :func:`validate` instead and add ``report.as_dict()`` to the
    plan's JSON under ``"replay"``, so that the output stays one JSON line."""
    if not getattr(args, "validate", False):
        return []
    report = validate(plan, args)
    if report is None:
        return ["replay: skipped (there is no plan to replay)"]
    lines = report.summary()
    lines = ["replay: " + lines[0]] + lines[1:]
    if getattr(args, "out", None) is not None:
        lines.append(f"  wrote {Path(args.out) / OUTPUT}")
    return lines


__all__ = ["OUTPUT", "add_arguments", "run_validation", "validate"]
