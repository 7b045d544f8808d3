"""Resumable JSON-lines result files shared by the benchmarks: every record is appended and
flushed as soon as it is finished, so an interrupted run loses nothing and a rerun skips what is
there. The one implementation lives in :mod:`grasp_opt.bench.records`; this module re-exports it
for the scripts here, which put this folder on ``sys.path``."""

from __future__ import annotations

from grasp_opt.bench.records import append_record, load_records, still_to_do

__all__ = ["append_record", "load_records", "still_to_do"]
