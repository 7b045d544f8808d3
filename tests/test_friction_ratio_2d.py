"""benchmarks/friction_ratio_2d.py: its pushes are the friction tests' (seeded, 3 or 4 contacts,
a frictionless twin that differs only in mu), and it reports every push's verdict and a ratio."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import friction_ratio_2d  # noqa: E402

from grasp_opt.bench.problems import random_pushes_2d  # noqa: E402


def test_the_pushes_are_seeded_and_their_twins_differ_only_in_friction():
    first, again = random_pushes_2d(3, 4), random_pushes_2d(3, 4)
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a.wrench_normal, b.wrench_normal)
        assert 3 <= a.n_contacts <= 4 and np.any(a.friction > 0)
        twin = friction_ratio_2d.frictionless(a)
        assert np.all(twin.friction == 0)
        np.testing.assert_array_equal(twin.wrench_normal, a.wrench_normal)
        np.testing.assert_array_equal(twin.hand_normal_velocity, a.hand_normal_velocity)
        np.testing.assert_array_equal(twin.external_wrench, a.external_wrench)


def test_the_report_counts_every_push(capsys):
    assert friction_ratio_2d.main(["--seed", "3", "--count", "3", "--repeat", "1"]) == 0
    line = capsys.readouterr().out
    counts = [int(k) for k in re.findall(r"(?:jam|optimal|unstable|solver_failed) (\d+)", line)]
    assert sum(counts) == 3
    median = float(re.search(r"median ([0-9.]+)", line).group(1))
    assert median > 0
