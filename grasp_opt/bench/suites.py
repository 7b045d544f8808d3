"""The ``quick`` and ``full`` suites: which problem sets, contact counts, seeds, shipped sets,
presets and time limit; and building a suite's instances with their references.

``quick`` finishes in about a minute and a half on two cores (measured: see the README); ``full`` spans
3–64 contacts with three draws per size and takes much longer (run it on a cluster with
``--executor dask``).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

from ..data import sets_folder
from ..solvers.base import PRESETS
from .instances import Instance, load_set, with_references
from .problems import SETS, generate, ladder

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

#: The shipped fixed sets: package data (:mod:`grasp_opt.data`; ``benchmarks/sets/`` in the
#: checkout), so an installed wheel has them too. A set missing from it is named in the report.
SETS_DIR = sets_folder()


@dataclass(frozen=True)
class Suite:
    """``sizes``: contact counts per problem set; ``count`` draws per family and size;
    ``ladders``: contact counts of a set's deterministic scenes (:func:`~.problems.ladder`: one
    of each per size); ``fixed``: shipped set files (in :data:`SETS_DIR`) to add; ``every``: of
    these files, take only every k-th instance (file name -> k; the others whole); ``timeout``
    per run (s)."""

    name: str
    sizes: dict[str, tuple[int, ...]]
    count: int
    seed: int
    fixed: tuple[str, ...]
    timeout: float
    presets: tuple[str, ...] = PRESETS
    description: str = ""
    sets: tuple[str, ...] = field(default=())
    every: dict[str, int] = field(default_factory=dict)
    ladders: dict[str, tuple[int, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.sets:
            object.__setattr__(self, "sets", tuple(SETS))


SUITES: dict[str, Suite] = {s.name: s for s in (
    Suite("quick", {"lp2d": (3, 8, 16, 64), "lp3d": (3, 8, 24), "friction_mode_lp2d": (3, 8, 32),
                    "friction_mode_socp3d": (4, 8, 16), "mode_enumeration": (3,), "closure_lp": (3, 8, 24)},
          count=1, seed=0, fixed=("closed_form.json", "frozen_small.json", "planning_fig18.json"), timeout=10.0,
          every={"planning_fig18.json": 5}, ladders={"mode_enumeration": (3, 4)},
          description="one draw per family at a few sizes, the boxes on 2-3 supports (2D) and 3 supports (3D), the "
                      "closed-form and small frozen sets, and every 5th step of the Fig. 18 planning run"),
    Suite("full", {"lp2d": (3, 4, 6, 8, 12, 16, 24, 32, 48, 64), "lp3d": (3, 4, 6, 8, 12, 18, 24, 32, 48, 64),
                   "friction_mode_lp2d": (3, 4, 6, 8, 12, 16, 24, 32, 48, 64),
                   "friction_mode_socp3d": (3, 4, 6, 8, 12, 16, 24, 32, 48, 64),
                   "mode_enumeration": (3, 4, 5, 6), "closure_lp": (3, 4, 6, 8, 12, 18, 24, 32, 48, 64)},
          count=3, seed=0, fixed=("closed_form.json", "frozen_small.json", "frozen_large.json", "planning_fig18.json",
                                  "planning_more.json"), timeout=60.0, ladders={"mode_enumeration": (3, 4, 5, 6, 7, 8)},
          description="three draws per family at every size from 3 to 64 contacts, the boxes on 2-7 supports (2D) and "
                      "3-6 supports (3D), and every shipped set (all steps of every planning run)"),
)}


#: The modules whose code decides the instances and their references.
_SOURCES = ("problems.py", "closed_form.py", "instances.py", "evaluate.py")


def signature(suite: Suite, sets_dir: Traversable | None) -> str:
    """What determines a suite's instances: its definition, the shipped files' contents and the
    code that generates and solves them."""
    files = {name: hashlib.sha1((sets_dir / name).read_bytes()).hexdigest()
             for name in suite.fixed if sets_dir is not None and (sets_dir / name).is_file()}
    code = hashlib.sha1(b"".join((Path(__file__).parent / m).read_bytes() for m in _SOURCES)).hexdigest()
    body = ([suite.name, suite.sizes, suite.count, suite.seed, suite.sets, files, code] + ([suite.every] if suite.every else [])
            + ([suite.ladders] if suite.ladders else []))
    body = json.dumps(body, sort_keys=True)
    return hashlib.sha1(body.encode()).hexdigest()[:16]


def build_instances(suite: Suite, sets_dir: Traversable | None = SETS_DIR, progress: Callable[[int], None] | None = None,
                    notes: list[str] | None = None) -> list[Instance]:
    """The suite's generated instances and its shipped ones (restricted to ``suite.sets``), each
    with its references (computed here for the generated ones; the shipped ones carry theirs)."""
    instances: list[Instance] = []
    for name in suite.sets:
        instances += generate(name, suite.sizes.get(name, ()), suite.count, suite.seed) + ladder(name, suite.ladders.get(name, ()))
    for file in suite.fixed:
        path = None if sets_dir is None else sets_dir / file
        if path is None or not path.is_file():
            if notes is not None:
                notes.append(f"shipped set {file} not found (looked in {sets_dir}); only the generated instances ran")
            continue
        stored = load_set(path)
        taken = [i for i in stored[:: suite.every.get(file, 1)] if i.set in suite.sets]
        instances += taken
        if notes is not None:  # the report names every shipped set it read, even one a --limit run never reached
            notes.append(f"shipped set {file}: {len(taken)} of its {len(stored)} instances in this suite")
    out = []
    for instance in instances:
        out.append(instance if instance.references else with_references(instance))
        if progress is not None:
            progress(1)
    return out


def cached_instances(suite: Suite, cache: Path, sets_dir: Traversable | None = SETS_DIR, progress: Callable[[int], None] | None = None,
                     notes: list[str] | None = None) -> list[Instance]:
    """:func:`build_instances`, stored in ``cache`` (JSON) and reused while the suite's
    :func:`signature` is unchanged, so a resumed sweep does not recompute its references."""
    sig = signature(suite, sets_dir)
    if cache.exists():
        try:
            body = json.loads(cache.read_text())
            if body.get("signature") == sig:
                if notes is not None:
                    notes.extend(body.get("notes", []))
                return [Instance.from_dict(d) for d in body["instances"]]
        except (json.JSONDecodeError, KeyError, TypeError):
            pass  # a damaged cache is rebuilt
    mine: list[str] = []
    instances = build_instances(suite, sets_dir, progress, mine)
    cache.parent.mkdir(parents=True, exist_ok=True)
    tmp = cache.with_suffix(".tmp")
    tmp.write_text(json.dumps({"signature": sig, "suite": suite.name, "notes": mine, "instances": [i.to_dict() for i in instances]}))
    tmp.replace(cache)
    if notes is not None:
        notes.extend(mine)
    return instances


def restricted(suite: Suite, sets: Sequence[str] | None) -> Suite:
    """``suite`` over only ``sets`` (all of them when None)."""
    return suite if not sets else replace(suite, sets=tuple(s for s in SETS if s in set(sets)))
