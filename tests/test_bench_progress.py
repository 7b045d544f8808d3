"""The benchmark scripts' progress bar (grasp_opt.bench.progress.progress_bar): on stderr, only
on a terminal, never with nothing to do or with --no-progress."""

from __future__ import annotations

import io
import sys

import pytest

from grasp_opt.bench.progress import progress_bar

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
