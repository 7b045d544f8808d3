"""Packaging: the metadata, the package data the wheel carries, and the packaged examples.

The wheel itself is built, installed outside the checkout and run by .ci/wheel_check.sh (CI);
these tests check, without building, that the configuration it is built from is complete.
"""

from __future__ import annotations

import fnmatch
import io
import re
import sys
from contextlib import redirect_stdout
from importlib import metadata
from pathlib import Path

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from grasp_opt import data
from grasp_opt.errors import ValidationError

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
SETUPTOOLS = PYPROJECT["tool"]["setuptools"]


def _shipped(folder: Path, suffixes: tuple[str, ...]) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file() and p.suffix in suffixes)


def test_metadata_is_complete_with_an_spdx_licence_and_its_file():
    project = PYPROJECT["project"]
    assert project["license"] == "MIT"  # an SPDX expression (PEP 639), not the deprecated table
    assert project["license-files"] == ["LICENSE"]
    licence = (ROOT / "LICENSE").read_text()
    assert licence.startswith("MIT License") and "Copyright (c) 2026 the grasp-opt developers" in licence
    requires = PYPROJECT["build-system"]["requires"]
    assert any(re.fullmatch(r"setuptools>=(\d+).*", r) and int(re.match(r"setuptools>=(\d+)", r).group(1)) >= 77 for r in requires), \
        "the SPDX licence string needs setuptools >= 77"
    assert project["authors"] and project["classifiers"]
    assert "Typing :: Typed" in project["classifiers"]
    assert not any("License ::" in c for c in project["classifiers"])  # PEP 639: the licence expression says it
    assert {"Homepage", "Repository", "Issues", "Changelog"} <= set(project["urls"])
    assert (ROOT / "grasp_opt" / "py.typed").is_file() and "py.typed" in SETUPTOOLS["package-data"]["grasp_opt"]


def test_every_python_package_folder_is_in_the_packages_list():
    """An explicit list (for grasp_opt.formulations' package-dir): a new subpackage left out of it
    would be missing from the wheel, and only the installed user would notice."""
    listed = set(SETUPTOOLS["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "grasp_opt").rglob("*.py")
             if "__pycache__" not in p.parts and "data" not in p.relative_to(ROOT / "grasp_opt").parts[:1]}
    found.add("grasp_opt.data")
    assert found <= listed, f"add to [tool.setuptools] packages: {sorted(found - listed)}"


@pytest.mark.parametrize("folder, package, suffixes", [
    ("examples", "grasp_opt.data.examples", (".toml", ".json")),
    (Path("benchmarks") / "sets", "grasp_opt.data.sets", (".json",)),
])
def test_every_shipped_file_is_package_data(folder, package, suffixes):
    """Each file under examples/ and benchmarks/sets/ matches a package-data pattern of a listed
    package (the symlinks under grasp_opt/data map the folders into the package)."""
    source = ROOT / folder
    link = ROOT / "grasp_opt" / "data" / package.rsplit(".", 1)[1]
    assert link.is_symlink() and link.resolve() == source.resolve()
    patterns = SETUPTOOLS["package-data"]
    for name in _shipped(source, suffixes):
        *sub, leaf = name.split("/")
        owner = ".".join([package, *sub])
        assert owner in SETUPTOOLS["packages"], f"{folder}/{name}: add {owner} to the packages"
        assert any(fnmatch.fnmatch(leaf, pat) for pat in patterns.get(owner, ())), f"{folder}/{name}: no package-data pattern"


def test_the_packaged_data_is_the_shipped_folders():
    assert data.example_names() == _shipped(ROOT / "examples", (".toml", ".json"))
    assert data.set_names() == [p.name for p in sorted((ROOT / "benchmarks" / "sets").glob("*.json"))]
    from grasp_opt.bench.suites import SETS_DIR, SUITES

    assert {f for s in SUITES.values() for f in s.fixed} <= set(data.set_names())
    assert (SETS_DIR / "closed_form.json").read_bytes() == (ROOT / "benchmarks" / "sets" / "closed_form.json").read_bytes()


@pytest.mark.parametrize("name", ["plan/fig18.toml", "plan/fig18", "example:plan/fig18", "examples/plan/fig18.toml"])
def test_an_example_is_named_with_or_without_its_folder_prefix_and_extension(name):
    found = data.example(name)
    assert found.read_bytes() == (ROOT / "examples" / "plan" / "fig18.toml").read_bytes()


@pytest.mark.parametrize("name, problem", [("nope", "no packaged example"), ("regions", "no packaged example")])
def test_an_unknown_example_names_the_field_and_lists_the_examples(name, problem):
    with pytest.raises(ValidationError) as info:
        data.example(name)
    assert info.value.field == "example" and problem in info.value.problem
    assert "two_finger_lift.toml" in info.value.fix


def test_examples_paths_fall_back_to_the_package_only_where_no_such_file_exists(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # outside the checkout: the README's paths name the packaged examples
    assert data.resolve_scenario("examples/two_finger_lift.toml") is not None
    assert data.resolve_scenario("examples/no_such_example.toml") is None  # the reader reports the missing file
    assert data.resolve_scenario("two_finger_lift.toml") is None  # a plain path is always the user's
    own = tmp_path / "examples" / "two_finger_lift.toml"
    own.parent.mkdir()
    own.write_text("# the user's own file wins\n")
    assert data.resolve_scenario("examples/two_finger_lift.toml") is None
    assert data.resolve_scenario("example:two_finger_lift") is not None  # the prefix always means the package


def test_the_suite_notes_name_every_shipped_set_it_reads(tmp_path):
    from grasp_opt.bench.suites import SUITES, build_instances, restricted

    suite = restricted(SUITES["quick"], ["planning"])  # shipped instances only: no reference solves
    notes: list[str] = []
    instances = build_instances(suite, notes=notes)
    for file in suite.fixed:
        assert any(n.startswith(f"shipped set {file}: ") for n in notes), (file, notes)
    assert {i.source for i in instances} == {"planning_fig18.json"}
    missing: list[str] = []
    assert build_instances(suite, sets_dir=tmp_path, notes=missing) == []
    assert all(any(f"shipped set {file} not found" in n for n in missing) for file in suite.fixed)


def test_version_prints_the_installed_version_which_is_pyprojects(capsys):
    from grasp_opt.cli import main

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    installed = metadata.version("grasp-opt")
    assert capsys.readouterr().out == f"grasp-opt {installed}\n"
    assert installed == PYPROJECT["project"]["version"], "reinstall (make install) after changing the version"


def test_build_parser_has_no_side_effects_and_knows_every_command():
    from grasp_opt.cli import build_parser

    out = io.StringIO()
    with redirect_stdout(out):
        parser = build_parser()
    assert out.getvalue() == ""
    commands = parser._subparsers._group_actions[0].choices  # noqa: SLF001 (argparse keeps them there)
    assert {"solvers", "examples", "motion", "regions", "bench", "plan"} <= set(commands)
    before = parser.parse_args(["-q", "motion", "x.toml"])
    after = parser.parse_args(["motion", "x.toml", "-vv"])
    assert (before.quiet, before.verbose) == (True, None) and (after.quiet, after.verbose) == (None, 2)


def test_the_changelog_follows_keep_a_changelog():
    text = (ROOT / "CHANGELOG.md").read_text()
    assert "keepachangelog.com" in text and "## [Unreleased]" in text
    assert f"## [{PYPROJECT['project']['version']}]" in text
    for heading in ("### Added",):
        assert heading in text
