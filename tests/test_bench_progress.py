"""The benchmark scripts' progress bar (grasp_opt.bench.progress.progress_bar): on stderr, only
on a terminal, never with nothing to do or with --no-progress, a silent stand-in without tqdm;
and their one loop (grasp_opt.bench.records.ResumableRun): resume, --limit, --fresh, Ctrl-C."""

from __future__ import annotations

import io
import json
import sys

import pytest

from grasp_opt.bench.progress import progress_bar
from grasp_opt.bench.records import ResumableRun, append_record

pytest.importorskip("tqdm")


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_bar_draws_on_a_terminal_stderr_and_leaves_stdout_alone(monkeypatch, capsys):
    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    bar = progress_bar(4, "solve", desc="lp")
    assert not bar.disable
    bar.update(4)
    bar.close()
    assert "4/4" in terminal.getvalue() and "solve" in terminal.getvalue()
    assert capsys.readouterr().out == ""


@pytest.mark.parametrize(("total", "shown", "tty"), [(4, True, False), (4, False, True), (0, True, True)])
def test_the_bar_hides_off_a_terminal_with_no_progress_or_nothing_to_do(monkeypatch, total, shown, tty):
    stream = Terminal() if tty else io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    bar = progress_bar(total, "record", shown=shown, unit_scale=True)
    assert bar.disable
    bar.set_description("n=3")
    bar.update(total)
    bar.close()
    assert stream.getvalue() == ""


def test_without_tqdm_the_bar_is_a_silent_stand_in(monkeypatch, capsys):
    """--no-progress runs, and library callers, need no tqdm; a bar's ``write`` still prints."""
    monkeypatch.setitem(sys.modules, "tqdm", None)  # as if not installed: importing it raises ImportError
    monkeypatch.setattr(sys, "stderr", Terminal())
    bar = progress_bar(3, "case")
    assert bar.disable
    bar.set_description("x")
    bar.set_postfix_str("y")
    bar.update(3)
    bar.write("n=3: done")
    bar.close()
    assert sys.stderr.getvalue() == "" and capsys.readouterr().out == "n=3: done\n"


def test_a_bar_of_unknown_length_is_shown_and_counts(monkeypatch):
    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    bar = progress_bar(None, "instance", desc="instances")
    assert not bar.disable
    bar.update(2)
    bar.close()
    assert "2instance" in terminal.getvalue().replace(" ", "")


# --- the scripts' loop: grasp_opt.bench.records.ResumableRun ------------------------------------
def _key(record):
    return (record["seed"], record["i"])


def _solve_all(path, planned, *, fresh=False, limit=None, interrupt_at=None, noun="item"):
    """The loop of a benchmark script over ``planned`` indices: a record per index, its value the
    square of the index; ``interrupt_at``: Ctrl-C when that index comes up."""
    run = ResumableRun.open(path, key=_key, schema=1, fresh=fresh)
    todo = run.still_to_do(planned, lambda i: (0, i), noun, limit)
    solved = []
    with run.loop(len(todo), noun, shown=False) as bar:
        for i in todo:
            if i == interrupt_at:
                raise KeyboardInterrupt
            run.keep({"schema": 1, "seed": 0, "i": i, "value": i * i})
            solved.append(i)
            bar.update(1)
    return run, solved


def _file_keys(path):
    """The keys of the complete lines of ``path``, in file order (a line cut short is no record)."""
    keys = []
    for line in path.read_text().splitlines():
        try:
            keys.append(_key(json.loads(line)))
        except json.JSONDecodeError:
            continue
    return keys


def test_a_resumed_run_after_ctrl_c_appends_only_the_missing_records(tmp_path, capsys):
    path = tmp_path / "records.jsonl"
    planned = list(range(6))
    run, solved = _solve_all(path, planned, interrupt_at=3)
    assert run.interrupted and solved == [0, 1, 2] and run.written == 3
    assert _file_keys(path) == [(0, 0), (0, 1), (0, 2)]  # the finished records are on disk
    assert run.exit_code(0) == 130
    assert "interrupted: finished records are kept in" in capsys.readouterr().err
    with path.open("a") as f:  # and the interruption cut a line short
        f.write('{"schema": 1, "seed": 0, "i": 3, "val')
    again, solved = _solve_all(path, planned)
    assert "resuming: 3 finished item(s) found" in capsys.readouterr().err
    assert solved == [3, 4, 5] and not again.interrupted and again.exit_code(1) == 1
    assert _file_keys(path) == [(0, i) for i in planned]  # each once: nothing lost, nothing run twice
    assert [r["value"] for r in again.records] == [i * i for i in planned]
    assert _solve_all(path, planned)[1] == []  # complete: a rerun solves nothing


def test_limit_solves_the_first_k_missing_and_fresh_starts_over(tmp_path, capsys):
    path = tmp_path / "records.jsonl"
    planned = list(range(5))
    assert _solve_all(path, planned, limit=2)[1] == [0, 1]
    assert _solve_all(path, planned, limit=2)[1] == [2, 3]
    run, solved = _solve_all(path, planned, fresh=True, limit=1)
    assert solved == [0] and [r["i"] for r in run.records] == [0] and _file_keys(path) == [(0, 0)]


def test_records_of_another_schema_or_a_repeated_key_do_not_count(tmp_path):
    path = tmp_path / "records.jsonl"
    for record in ({"schema": 0, "seed": 0, "i": 0}, {"schema": 1, "seed": 0, "i": 1, "value": 1},
                   {"schema": 1, "seed": 0, "i": 1, "value": -1}):
        append_record(path, record)
    run, solved = _solve_all(path, [0, 1])
    assert solved == [0]  # the old schema's record is run again
    assert [(r["i"], r["value"]) for r in run.records] == [(1, 1), (0, 0)]  # of one key, the first record counts


def test_an_error_in_the_loop_is_not_taken_for_an_interruption(tmp_path):
    run = ResumableRun.open(tmp_path / "records.jsonl", key=_key)
    with pytest.raises(ZeroDivisionError), run.loop(1, "item", shown=False):
        run.keep({"seed": 0, "i": 0})
        1 / 0  # noqa: B018
    assert not run.interrupted and run.exit_code(0) == 0 and run.done == {(0, 0)}
