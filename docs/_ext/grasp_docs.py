"""Sphinx extension: the pages that are generated from grasp-opt's own registries at build time.

On ``config-inited`` (before Sphinx reads any page) it writes into ``docs/_generated/``:

* ``solvers_table.md``: the solver table, from the solver registry (``grasp_opt.solvers.table``,
  the same table ``grasp-opt solvers --markdown`` prints; built-in backends only);
* ``formulations_table.md``: the formulation table, from the formulation registry
  (``grasp_opt.available_formulations()``: name, module, program, equations, role, cones);
* ``notebooks/*.ipynb``: copies of ``notebooks/*.ipynb`` (stored without outputs), which myst-nb
  executes once per change (``nb_execution_mode = "cache"``) and shows with their outputs.

The pages include the tables with ``{include}``, so nothing in ``docs/`` is written by hand that a
registry knows. A file is rewritten only when its content changes, so an unchanged registry or
notebook does not make Sphinx rebuild (or myst-nb re-execute) anything.

It also escapes the docstrings' ``|x|`` (absolute values) for autodoc: reStructuredText would
read them as substitution references.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"
_CONE_ORDER = ("zero", "nonneg", "soc")  # as the solver table lists them


def solvers_table() -> str:
    """The solver table as the docs show it (Markdown, built-in backends, registry order)."""
    from grasp_opt.solvers.registry import builtin_backends
    from grasp_opt.solvers.table import markdown_table

    return markdown_table(builtin_backends().values())


def formulations_table() -> str:
    """The formulation table (Markdown): one row per registered formulation, sorted by name."""
    from grasp_opt import available_formulations

    rows = ["| name | module | program | equations | role | cones | quadratic objective |", "|---|---|---|---|---|---|---|"]
    for name, f in sorted(available_formulations().items()):
        module = type(f).__module__.rsplit(".", 1)[-1]
        cones = ", ".join(sorted(f.cones, key=lambda c: (_CONE_ORDER.index(c) if c in _CONE_ORDER else len(_CONE_ORDER), c)))
        cells = (f"`{name}`", f"`formulations/{module}.py`", f.title, f.equations or "—", f.role.value, cones,
                 "yes" if f.quadratic_objective else "no")
        rows.append("| " + " | ".join(str(c).replace("|", "\\|").replace("\n", " ") for c in cells) + " |")
    return "\n".join(rows) + "\n"


def _write_if_changed(path: Path, data: bytes) -> bool:
    if path.exists() and path.read_bytes() == data:
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return True


def write_generated(out: Path = GENERATED) -> list[Path]:
    """Write every generated file into ``out``; return the ones that changed."""
    changed = []
    for name, text in (("solvers_table.md", solvers_table()), ("formulations_table.md", formulations_table())):
        if _write_if_changed(out / name, text.encode("utf-8")):
            changed.append(out / name)
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        if _write_if_changed(out / "notebooks" / nb.name, nb.read_bytes()):
            changed.append(out / "notebooks" / nb.name)
    return changed


_LITERAL = re.compile(r"(``.*?``)")


def escape_bars(line: str) -> str:
    """``|x|`` (an absolute value, as the docstrings write it) outside inline literals, escaped so
    that reStructuredText does not read it as a substitution reference."""
    parts = _LITERAL.split(line)
    return "".join(p if p.startswith("``") else p.replace("|", "\\|") for p in parts)


def _on_docstring(app: Any, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    lines[:] = [escape_bars(line) for line in lines]


def _on_config_inited(app: Any, config: Any) -> None:
    write_generated()


def setup(app: Any) -> dict[str, Any]:
    app.connect("config-inited", _on_config_inited)
    app.connect("autodoc-process-docstring", _on_docstring)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
