"""Resumable JSON-lines result files shared by the benchmarks: every record is appended and
flushed as soon as it is finished, so an interrupted run loses nothing and a rerun skips what is
there. :class:`ResumableRun` is the scripts' one loop around them (load the finished records,
:meth:`~ResumableRun.still_to_do` says how much a resumed run found and applies ``--limit``,
:meth:`~ResumableRun.keep` appends a record, :meth:`~ResumableRun.loop` draws the progress bar
and catches Ctrl-C, :meth:`~ResumableRun.exit_code` says how to resume); :func:`progress_bar` is
the one bar of loops that keep no records. The implementations live in
:mod:`grasp_opt.bench.records` and :mod:`grasp_opt.bench.progress`; this module re-exports them
for the scripts here, which put this folder on ``sys.path``."""

from __future__ import annotations

from grasp_opt.bench.progress import progress_bar
from grasp_opt.bench.records import ResumableRun, append_record, interrupted_run, load_records, still_to_do

__all__ = ["ResumableRun", "append_record", "interrupted_run", "load_records", "progress_bar", "still_to_do"]
