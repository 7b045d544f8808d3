"""Commands that never solve a program do not import cvxpy, CasADi or matplotlib (issue 12:
startup). Asserted on ``sys.modules`` in a fresh interpreter, not on wall time."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("cvxpy", "casadi", "matplotlib")


@pytest.mark.parametrize("argv", [["--help"], ["solvers"], ["solvers", "--json"], ["regions", "--help"],
                                  ["regions", "examples/regions/three_point.toml", "--json"]], ids=" ".join)
def test_light_commands_import_no_solver_stack(argv):
    code = "\n".join([
        "import sys, contextlib, io", "import grasp_opt.cli as cli",
        "with contextlib.redirect_stdout(io.StringIO()):", "    try:", f"        cli.main({argv!r})",
        "    except SystemExit:", "        pass", f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))"])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "[]", out.stdout


def test_import_grasp_opt_is_light_and_names_resolve_on_use():
    code = ("import sys, grasp_opt\nassert 'cvxpy' not in sys.modules\n"
            "solve = grasp_opt.solve\nassert 'cvxpy' in sys.modules or solve is not None\n"
            "assert set(grasp_opt.__all__) <= set(dir(grasp_opt))\n"
            "print(all(getattr(grasp_opt, n) is not None for n in grasp_opt.__all__))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "True"


def test_help_builds_every_parser_without_the_planner_or_the_friction_search():
    """The CLI's parsers come from the cli modules of planning, replay and bench; their packages
    import the planner, MuJoCo's replay and the friction search only when a command uses them."""
    heavy = ("grasp_opt.friction", "grasp_opt.planning.planner", "grasp_opt.planning.simulate", "grasp_opt.replay.replay")
    code = "\n".join([
        "import sys, contextlib, io", "import grasp_opt.cli as cli",
        "with contextlib.redirect_stdout(io.StringIO()):", "    try:", "        cli.main(['--help'])",
        "    except SystemExit:", "        pass", f"print(sorted(m for m in {heavy!r} if m in sys.modules))"])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "[]", out.stdout


@pytest.mark.parametrize("package", ["grasp_opt.planning", "grasp_opt.replay"])
def test_lazy_packages_resolve_every_public_name(package):
    code = (f"import importlib\nm = importlib.import_module({package!r})\n"
            "assert set(m.__all__) <= set(dir(m))\n"
            "print(all(getattr(m, n) is not None for n in m.__all__))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "True"
