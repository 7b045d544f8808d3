"""The README stays short, its quick start prints what it shows, and its links lead somewhere.

(tests/test_docs.py runs every code block of the README and the docs; this file holds the README
to what issue 14 asks of it.)
"""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def _quick_start() -> tuple[str, str]:
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Quick start"):]
    section = section[:section.index("\n## ", 3)]
    code = re.search(r"```python\n(.*?)```", section, flags=re.S)
    output = re.search(r"```text\n(.*?)```", section, flags=re.S)
    assert code and output, "the quick start has a python block and its printed output"
    return code.group(1), output.group(1)


def test_the_readme_is_short():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 200, f"README.md has {len(lines)} lines; move the detail into docs/"


def test_the_quick_start_prints_what_the_readme_shows(monkeypatch):
    monkeypatch.chdir(ROOT)
    code, expected = _quick_start()
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md quick start", "exec"), {"__name__": "__readme__"})  # noqa: S102
    assert out.getvalue() == expected, f"the quick start printed\n{out.getvalue()}but the README shows\n{expected}"
    # the lever rule, independently: 2 kg under gravity on contacts 0.1 m and 0.2 m from the centre of mass
    weight = 2.0 * 9.81
    assert f"'left': {round(weight * 2 / 3, 3)}" in expected and f"'right': {round(weight / 3, 3)}" in expected


def test_the_readme_states_the_two_set_up_commands_and_links_the_docs():
    text = README.read_text(encoding="utf-8")
    assert "make demo" in text and "make test" in text and "make docs" in text
    for page in ("docs/guide/friction.md", "docs/guide/planning.md", "docs/guide/installation.md", "docs/cli.md", "docs/api/index.md"):
        assert f"]({page})" in text, f"the README does not link {page}"
        assert (ROOT / page).is_file()
    assert len(re.findall(r"^!\[", text, flags=re.M)) == 1, "one figure"
