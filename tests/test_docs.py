"""Every code block of the docs (docs/**/*.md and README.md) runs, or is checked, here.

What each fenced block's language means, and what this test does with it:

* ``python``: run, in order, in one namespace per page, in the checkout's root (so
  ``examples/...`` paths resolve); when the next block (blank lines only between) is ``text``,
  that block is the printed output and must match (a line may hold ``...`` for any text).
* ``console``: every ``$ grasp-opt ...`` line is run through the command line (exit 0); the lines
  after it, up to the next ``$``, are its output where shown (``...`` as above).
* ``sh``: commands too long for the test suite (benchmarks, ``make demo``, the full suite): each
  line is checked without running it — a ``grasp-opt`` command must parse with the CLI's
  parser, ``make T`` must name a Makefile target, a script or test file must exist and take
  the flags given, ``pip install 'grasp-opt[X]'`` must name an extra of pyproject.toml.
* ``toml`` / ``json``: parsed; a TOML scenario (``[[contacts]]``, ``[regions]`` or ``[plan]``) is
  loaded with the scenario reader of its kind, so the format shown is the format read.
* ``text``: output, usage synopses and sketches; not run.

Any other language fails, so a new block is either run or deliberately marked as text.
"""

from __future__ import annotations

import contextlib
import io
import json
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
KNOWN = {"python", "console", "sh", "toml", "json", "text"}
FENCE = re.compile(r"^(`{3,})\s*([^\s`]*)")


@dataclass(frozen=True)
class Block:
    page: Path
    line: int  # 1-based line of the opening fence
    lang: str
    code: str
    output: str | None = None  # the ``text`` block right after a ``python`` block


def fenced_blocks(path: Path) -> list[Block]:
    """The top-level fenced blocks of a Markdown page, with each python block's output block."""
    lines = path.read_text(encoding="utf-8").splitlines()
    raw: list[tuple[int, int, str, str]] = []  # (start, end, lang, code)
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, lang = m.group(1), m.group(2)
        j = i + 1
        while j < len(lines) and not lines[j].startswith(fence):
            j += 1
        raw.append((i, j, lang, "\n".join(lines[i + 1:j]) + "\n"))
        i = j + 1
    blocks, consumed = [], set()
    for k, (start, end, lang, code) in enumerate(raw):
        if lang.startswith("{") or k in consumed:  # MyST directives (toctree, eval-rst, include): not code
            continue
        output = None
        if lang == "python" and k + 1 < len(raw):
            n_start, _, n_lang, n_code = raw[k + 1]
            between = [s for s in lines[end + 1:n_start] if s.strip()]
            if n_lang == "text" and len(between) <= 1:  # at most one line of prose ("prints ...")
                output = n_code
                consumed.add(k + 1)
        blocks.append(Block(path, start + 1, lang, code, output))
    return blocks


def pages() -> list[Path]:
    found = [ROOT / "README.md"]
    for p in sorted(DOCS.rglob("*.md")):
        rel = p.relative_to(DOCS).parts
        if rel[0] in ("_build", "_generated"):
            continue
        found.append(p)
    return found


def _id(path: Path) -> str:
    return str(path.relative_to(ROOT))


def matches(expected: str, actual: str) -> bool:
    """Line by line; ``...`` in an expected line stands for any text; trailing blanks ignored."""
    exp = [s.rstrip() for s in expected.strip("\n").splitlines()]
    act = [s.rstrip() for s in actual.strip("\n").splitlines()]
    if len(exp) != len(act):
        return False
    for e, a in zip(exp, act, strict=True):
        pattern = ".*".join(re.escape(part) for part in e.split("..."))
        if not re.fullmatch(pattern, a):
            return False
    return True


# --- the inventory ------------------------------------------------------------------------------------
def test_the_docs_have_code_blocks_and_every_one_has_a_known_language():
    blocks = [b for p in pages() for b in fenced_blocks(p)]
    assert len(blocks) > 20
    unknown = [f"{_id(b.page)}:{b.line} ```{b.lang}" for b in blocks if b.lang not in KNOWN]
    assert not unknown, f"blocks of no known language (use one of {sorted(KNOWN)}): {unknown}"
    assert {b.lang for b in blocks} >= {"python", "console", "sh", "toml"}


# --- python ------------------------------------------------------------------------------------------
PYTHON_PAGES = [p for p in pages() if any(b.lang == "python" for b in fenced_blocks(p))]


@pytest.mark.parametrize("page", PYTHON_PAGES, ids=_id)
def test_python_blocks_run_and_print_what_the_page_shows(page, monkeypatch, tmp_path):
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict[str, object] = {"__name__": "__docs__"}
    for block in (b for b in fenced_blocks(page) if b.lang == "python"):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(block.code, f"{_id(page)}:{block.line}", "exec"), namespace)  # noqa: S102
        if block.output is not None:
            assert matches(block.output, out.getvalue()), (
                f"{_id(page)}:{block.line} printed\n{out.getvalue()}\nbut the page shows\n{block.output}")


# --- console -----------------------------------------------------------------------------------------
def console_commands() -> list[tuple[Block, str, str]]:
    found = []
    for p in pages():
        for b in fenced_blocks(p):
            if b.lang != "console":
                continue
            command, output = None, []
            for line in b.code.splitlines() + ["$ "]:
                if line.startswith("$ "):
                    if command is not None:
                        found.append((b, command, "\n".join(output)))
                    command, output = line[2:].strip() or None, []
                else:
                    output.append(line)
    return found


@pytest.mark.parametrize("block,command,output", console_commands(),
                         ids=[f"{_id(b.page)}:{b.line}" for b, _, _ in console_commands()])
def test_console_commands_run_and_print_what_the_page_shows(block, command, output):
    argv = shlex.split(command)
    assert argv[0] == "grasp-opt", f"{_id(block.page)}:{block.line}: a console block runs grasp-opt only (use sh for {argv[0]})"
    run = subprocess.run([sys.executable, "-m", "grasp_opt", *argv[1:]], capture_output=True, text=True, cwd=ROOT,
                         timeout=600, env={**_env(), "MPLBACKEND": "Agg"})
    assert run.returncode == 0, f"{command}: exit {run.returncode}\n{run.stderr}"
    if output.strip():
        assert matches(output, run.stdout), f"{command} printed\n{run.stdout}\nbut the page shows\n{output}"


def _env() -> dict[str, str]:
    import os

    return dict(os.environ)


# --- sh: checked without running -------------------------------------------------------------------------
@cache
def _makefile_targets() -> frozenset[str]:
    text = (ROOT / "Makefile").read_text(encoding="utf-8")
    return frozenset(m.group(1) for m in re.finditer(r"^([A-Za-z][\w-]*):", text, flags=re.M))


@cache
def _script_help(script: str) -> str:
    run = subprocess.run([sys.executable, script, "--help"], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert run.returncode == 0, f"{script} --help: exit {run.returncode}\n{run.stderr}"
    return run.stdout


@cache
def _extras() -> frozenset[str]:
    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    return frozenset(data["project"]["optional-dependencies"])


def _check_command(argv: list[str], where: str) -> None:
    while argv and re.fullmatch(r"[A-Z_]+=\S*", argv[0]):  # VAR=value prefixes
        argv = argv[1:]
    if argv and argv[0] == "time":
        argv = argv[1:]
    assert argv, f"{where}: an empty command"
    head = argv[0]
    if head == "grasp-opt":
        from grasp_opt.cli import _parser

        try:
            _parser().parse_args(argv[1:])
        except SystemExit as exc:
            raise AssertionError(f"{where}: `{shlex.join(argv)}` does not parse (exit {exc.code})") from None
    elif head == "make":
        targets = [a for a in argv[1:] if "=" not in a and not a.startswith("-")]
        assert targets and all(t in _makefile_targets() for t in targets), f"{where}: no Makefile target {targets}"
    elif head in ("python", ".venv/bin/python", "python3"):
        script = argv[1]
        assert (ROOT / script).is_file(), f"{where}: {script} does not exist"
        flags = [a.split("=")[0] for a in argv[2:] if a.startswith("--")]
        help_text = _script_help(script)
        missing = [f for f in flags if not re.search(rf"(?<![\w-]){re.escape(f)}(?![\w-])", help_text)]
        assert not missing, f"{where}: {script} takes no {missing}"
    elif head in (".venv/bin/pytest", "pytest"):
        files = [a for a in argv[1:] if not a.startswith("-")]
        assert files and all((ROOT / f.split("::")[0]).exists() for f in files), f"{where}: no test file {files}"
    elif head == "pip" and argv[1:2] == ["install"]:
        for spec in argv[2:]:
            m = re.fullmatch(r"grasp-opt\[([\w,-]+)\]", spec)
            assert m, f"{where}: pip install of something other than grasp-opt's extras: {spec}"
            assert set(m.group(1).split(",")) <= _extras(), f"{where}: no extra {m.group(1)} in pyproject.toml"
    elif head == "cp":
        # cp of a command's output into docs/: the target folders must exist
        for dest in argv[2::2]:
            assert (ROOT / dest).parent.is_dir(), f"{where}: no folder for {dest}"
    else:
        raise AssertionError(f"{where}: `{head}` is not a command this test knows how to check")


def sh_commands() -> list[tuple[str, list[str]]]:
    found = []
    for p in pages():
        for b in fenced_blocks(p):
            if b.lang != "sh":
                continue
            for k, line in enumerate(b.code.splitlines()):
                line = line.split("  #", 1)[0].split(" # ", 1)[0].strip()
                if not line or line.startswith("#"):
                    continue
                for part in line.split("&&"):
                    found.append((f"{_id(p)}:{b.line + 1 + k}", shlex.split(part)))
    return found


def test_sh_commands_name_real_commands_targets_scripts_and_flags():
    commands = sh_commands()
    assert len(commands) >= 15
    for where, argv in commands:
        _check_command(argv, where)


# --- toml and json -----------------------------------------------------------------------------------
def data_blocks() -> list[Block]:
    return [b for p in pages() for b in fenced_blocks(p) if b.lang in ("toml", "json")]


@pytest.mark.parametrize("block", data_blocks(), ids=[f"{_id(b.page)}:{b.line}" for b in data_blocks()])
def test_toml_and_json_blocks_parse_and_scenarios_load(block, tmp_path):
    if block.lang == "json":
        json.loads(block.code)
        return
    data = tomllib.loads(block.code)
    path = tmp_path / "scenario.toml"
    path.write_text(block.code, encoding="utf-8")
    from grasp_opt import scenario

    if "regions" in data:
        scenario.load_regions_scenario(path)
    elif "plan" in data:
        from grasp_opt.planning.scenario import load_plan_scenario

        load_plan_scenario(path)
    elif "contacts" in data:
        problem = scenario.load_scenario(path)
        assert len(problem.contacts) == len(data["contacts"])


# --- links between pages -------------------------------------------------------------------------------
def test_relative_links_of_the_readme_point_at_files():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    links = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)
    local = [link for link in links if not re.match(r"[a-z]+:", link)]
    assert len(local) >= 10
    missing = [link for link in local if not (ROOT / link).exists()]
    assert not missing, f"README.md links to missing files: {missing}"


# --- the tables generated from the registries -------------------------------------------------------------
def test_the_formulation_table_is_generated_from_the_registry(tmp_path):
    page = (DOCS / "guide" / "formulations.md").read_text(encoding="utf-8")
    assert "```{include} ../_generated/formulations_table.md" in page
    sys.path.insert(0, str(DOCS / "_ext"))
    try:
        import grasp_docs
    finally:
        sys.path.remove(str(DOCS / "_ext"))
    grasp_docs.write_generated(tmp_path)
    table = (tmp_path / "formulations_table.md").read_text(encoding="utf-8")
    from grasp_opt import available_formulations

    names = [line.split(" | ")[0].strip("| `") for line in table.splitlines()[2:]]
    assert names == sorted(available_formulations())
    assert "| `velocity` | `formulations/velocity_lp.py` |" in table and "(65) subject to (47)" in table
    assert sorted(p.name for p in (tmp_path / "notebooks").glob("*.ipynb")) == sorted(
        p.name for p in (ROOT / "notebooks").glob("*.ipynb"))
