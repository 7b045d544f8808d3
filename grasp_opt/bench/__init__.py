"""Solver benchmarks of grasp-opt's programs: problem sets, a resumable sweep, reports.

* :mod:`.problems` — seeded generators of the problem sets (2D/3D frictionless motion LPs,
  per-mode friction LPs and SOCPs, whole mode enumerations, form-closure LPs);
* :mod:`.instances` — an instance and its reference solution, as JSON (the shipped fixed sets in
  ``benchmarks/sets/*.json``), and how the references are computed;
* :mod:`.suites` — the ``quick`` and ``full`` suites: which sets, sizes, seeds and presets;
* :mod:`.tasks` — one run (instance x formulation x solver x preset) and its record;
* :mod:`.executors` — where runs execute: in this process, in guarded worker processes, or on a
  Dask cluster;
* :mod:`.runner` — the sweep: plan, resume, progress bar, one JSON line per finished run;
* :mod:`.records` — the resumable JSON-lines files (shared with ``benchmarks/``);
* :mod:`.stats` — shifted geometric means, percentiles, Dolan–Moré performance profiles;
* :mod:`.report` (with :mod:`.document` and :mod:`.plots`) — ``report.md``, ``report.html``
  and the PNG figures.

``grasp-opt bench --suite quick --out DIR`` runs it all (:mod:`.command`).
"""
