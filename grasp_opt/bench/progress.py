"""The one progress bar of grasp-opt's long-running loops (``grasp-opt bench`` and the resumable
scripts in ``benchmarks/``): a tqdm bar on stderr, so stdout keeps only the tables; drawn only on
a terminal, so a log file or a pipe gets no carriage-return noise."""

from __future__ import annotations

import sys
from typing import Any


class _NoBar:
    """What :func:`progress_bar` returns without tqdm (the bench extra): a bar that draws nothing,
    so ``--no-progress`` runs, and library callers, do not need tqdm. (``grasp-opt bench``
    refuses to draw bars without it before any work: :func:`grasp_opt.cli._extras`.)"""

    disable = True

    def update(self, n: float = 1) -> None:
        pass

    def set_description(self, desc: str | None = None, refresh: bool = True) -> None:
        pass

    def set_postfix_str(self, s: str = "", refresh: bool = True) -> None:
        pass

    def write(self, s: str, file: Any = None, end: str = "\n") -> None:
        print(s, file=file, end=end)  # tqdm.write's stream: stdout unless told

    def close(self) -> None:
        pass


def progress_bar(total: float | None, unit: str, *, shown: bool = True, **options: Any) -> Any:
    """A tqdm bar over ``total`` units of work (``unit``: what one step is, e.g. ``"solve"``;
    ``total`` None: not known in advance, the bar counts up).

    Hidden (a disabled bar: ``update``, ``set_description``, ``set_postfix_str`` and ``close`` do
    nothing) when ``shown`` is false (``--no-progress``), when there is nothing to do (``total``
    0), when stderr is not a terminal or when tqdm is not installed. ``options`` go to tqdm
    (``unit_scale``, ``desc``, ``initial``, ...)."""
    try:
        from tqdm import tqdm  # the bench extra; imported here so that --help does not need it
    except ImportError:
        return _NoBar()
    hidden = True if not shown or total == 0 else None  # None: tqdm hides itself off a terminal
    return tqdm(total=total, unit=unit, disable=hidden, file=sys.stderr, dynamic_ncols=True, **options)
