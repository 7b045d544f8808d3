"""benchmarks/friction_scenes.py: its scenes are the closed forms they claim, its records resume,
and its table says when the reference disagrees."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import friction_scenes  # noqa: E402

from grasp_opt import MotionStatus, solve_with_friction  # noqa: E402


@pytest.mark.parametrize("ratio, status", [(1.2, MotionStatus.OPTIMAL), (0.8, MotionStatus.UNSTABLE)])
def test_the_3d_incline_sticks_iff_mu_is_at_least_tan_alpha(ratio, status):
    problem = friction_scenes.incline_3d(ratio)
    assert problem.friction[0] == pytest.approx(ratio * math.tan(friction_scenes.INCLINE_ALPHA))
    result = solve_with_friction(problem)
    assert result.status is status
    if status is MotionStatus.OPTIMAL:  # at rest: the corners carry the weight
        assert sum(result.normal_forces) == pytest.approx(problem.mass * 9.81 * math.cos(friction_scenes.INCLINE_ALPHA), rel=1e-5)


def test_a_run_resumes_and_renders_its_table(tmp_path, capsys):
    out = tmp_path / "scenes.jsonl"
    assert friction_scenes.main(["--out", str(out), "--limit", "1", "--repeat", "1", "--no-progress"]) == 0
    first = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(first) == 1 and first[0]["method"] == "arrangement"
    assert friction_scenes.main(["--out", str(out), "--limit", "1", "--repeat", "1", "--no-progress"]) == 0
    assert "resuming: 1 finished scene(s)" in capsys.readouterr().err
    records = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(records) == 2 and records[0]["scene"] != records[1]["scene"]
    wrong = dict(records[0], method="dfs", power=(records[0]["power"] or 0.0) + 1.0)
    table = friction_scenes.markdown([*records, wrong])
    assert "**no**" in table and table.count("\n") == 3
