"""The progress bar of the resumable benchmark scripts in ``benchmarks/``: one tqdm bar on
stderr, so stdout keeps only the tables; drawn only on a terminal, so a log file or a pipe gets
no carriage-return noise."""

from __future__ import annotations

import sys
from typing import Any


def progress_bar(total: float, unit: str, *, shown: bool = True, **options: Any) -> Any:
    """A tqdm bar over ``total`` units of work (``unit``: what one step is, e.g. ``"solve"``).

    Hidden (a disabled bar: ``update``, ``set_description`` and ``close`` do nothing) when
    ``shown`` is false (``--no-progress``), when there is nothing to do (``total`` 0) or when
    stderr is not a terminal. ``options`` go to tqdm (``unit_scale``, ``desc``, ...)."""
    from tqdm import tqdm  # the bench extra; imported here so that --help does not need it

    hidden = True if not shown or not total else None  # None: tqdm hides itself off a terminal
    return tqdm(total=total, unit=unit, disable=hidden, file=sys.stderr, dynamic_ncols=True, **options)
