"""Resumable JSON-lines result files shared by the benchmarks: every record is appended and
flushed as soon as it is finished, so an interrupted run loses nothing and a rerun skips what is
there (:func:`still_to_do` says how much a resumed run found and applies ``--limit``,
:func:`interrupted_run` how to resume after Ctrl-C); and the one progress bar of their loops
(:func:`progress_bar`). The implementations live in :mod:`grasp_opt.bench.records` and
:mod:`grasp_opt.bench.progress`; this module re-exports them for the scripts here, which put
this folder on ``sys.path``."""

from __future__ import annotations

from grasp_opt.bench.progress import progress_bar
from grasp_opt.bench.records import append_record, interrupted_run, load_records, still_to_do

__all__ = ["append_record", "interrupted_run", "load_records", "progress_bar", "still_to_do"]
