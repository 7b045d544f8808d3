"""The solver table of the docs, rendered from the registry (never written by hand).

The docs build (``docs/_ext/grasp_docs.py``) writes it into ``docs/_generated/`` at every build,
so the solvers page cannot go stale. ``python -m grasp_opt.solvers.table`` prints it;
``--write FILE`` puts it between the markers :data:`BEGIN` and :data:`END` of a Markdown file of
your own, and ``--check FILE`` exits 1 when the block there is stale. ``grasp-opt solvers
--markdown`` prints it too.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from .base import Backend

BEGIN = "<!-- solver-table:begin -->"
END = "<!-- solver-table:end -->"
REGENERATE = "python -m grasp_opt.solvers.table --write FILE"

COLUMNS = ("name", "package (extra)", "via", "cones", "QP", "warm start", "time limit",
           "check tolerance", "default preset", "known issues")


def markdown_table(backends: Iterable[Backend] | None = None) -> str:
    """A markdown table of ``backends`` (default: every registered one, in preference order):
    name, package and extra, via, cones, QP, warm start, time-limit option, duality-check
    tolerance, the default preset's options with the reason for them, and the known issues."""
    if backends is None:
        from .registry import backends as registered

        backends = registered().values()
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for b in backends:
        cells = (
            b.name,
            f"{b.module} ({f'`{b.extra}`' if b.extra else 'core'})",
            b.via,
            ", ".join(sorted(b.cones, key=_cone_order)),
            "yes" if b.quadratic_objective else "no",
            "yes" if b.warm_start else "no",
            f"`{b.time_limit.path}` ({b.time_limit.unit})" if b.time_limit else "none (iteration limit only)",
            _number(b.check_tolerance),
            _preset(b.presets.get("default", {})) + (f" — {b.preset_reasons['default']}" if "default" in b.preset_reasons else ""),
            "; ".join(_issue(i) for i in b.known_issues) or "—",
        )
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(lines) + "\n"


def readme_block(backends: Iterable[Backend] | None = None) -> str:
    """The table between its markers, as the README holds it (the built-in backends only, so
    that a backend registered in this process does not end up in the docs)."""
    if backends is None:
        from .registry import builtin_backends

        backends = builtin_backends().values()
    return f"{BEGIN}\n{markdown_table(backends)}{END}"


def current_block(text: str) -> str | None:
    """The block between the markers in ``text`` (markers included), or None without them."""
    start, end = text.find(BEGIN), text.find(END)
    if start < 0 or end < start:
        return None
    return text[start:end + len(END)]


def write(path: str | Path) -> bool:
    """Replace the block between the markers in ``path`` by the generated table; True when the
    file changed. ``ValueError`` when the file has no markers."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    block = current_block(text)
    if block is None:
        raise ValueError(f"{path} has no {BEGIN} ... {END} markers")
    new = text.replace(block, readme_block(), 1)
    if new != text:
        path.write_text(new, encoding="utf-8")
    return new != text


def _cone_order(cone: str) -> int:
    order = ("zero", "nonneg", "soc", "psd", "exp", "pow3d", "pownd")
    return order.index(cone) if cone in order else len(order)


def _number(value: Any) -> str:
    """As Python would read it, shortest: 1e-09 -> 1e-9, 200000 -> 200_000, True -> True."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, int):
        return f"{value:_}"
    if value != 0 and math.isfinite(value):
        mantissa, exponent = f"{value:.12e}".split("e")
        if abs(int(exponent)) >= 4:
            return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"
    return f"{value:g}"


def _preset(options: Mapping[str, Any], prefix: str = "") -> str:
    parts = []
    for key, value in options.items():
        if isinstance(value, Mapping):
            parts.append(_preset(value, f"{prefix}{key}."))
        else:
            parts.append(f"`{prefix}{key}={_number(value)}`")
    return ", ".join(parts) or "its own defaults"


def _issue(issue: Any) -> str:
    scene = getattr(issue, "reproduced_by", None)
    return str(getattr(issue, "summary", issue)) + (f" (`tests/data/{scene}`)" if scene else "")


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m grasp_opt.solvers.table", description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--write", metavar="FILE", help="replace the table between the markers in FILE")
    group.add_argument("--check", metavar="FILE", help="exit 1 when the table in FILE is stale")
    args = parser.parse_args(argv)
    if args.write:
        changed = write(args.write)
        print(f"{args.write}: solver table {'updated' if changed else 'already current'}")
        return 0
    if args.check:
        block = current_block(Path(args.check).read_text(encoding="utf-8"))
        if block != readme_block():
            print(f"{args.check}: the solver table is stale; regenerate it with `{REGENERATE}`", file=sys.stderr)
            return 1
        return 0
    sys.stdout.write(markdown_table())
    return 0


if __name__ == "__main__":
    sys.exit(main())
