#!/usr/bin/env bash
# The wheel works on its own: build it from a clean copy of the sources (the files git tracks or
# would track), install it with every extra (versions from constraints.txt) into a fresh virtual
# environment outside the checkout, and from an empty folder run what a new user runs first:
# --version, the packaged examples (motion, regions, plan) and a short quick-suite bench whose
# report must name every shipped set of the suite. Any failure exits non-zero.
#   bash .ci/wheel_check.sh            (PYTHON=python3.11 to pick the interpreter; KEEP=1 keeps the folder)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
PYTHON="${PYTHON:-python3}"
WORK="$(mktemp -d "${TMPDIR:-/tmp}/grasp-opt-wheel.XXXXXX")"
[ -n "${KEEP:-}" ] || trap 'rm -rf "$WORK"' EXIT
START=$SECONDS
say() { echo "wheel check [$((SECONDS - START)) s]: $*"; }
fail() { echo "wheel check: FAILED: $*" >&2; exit 1; }

say "sources -> $WORK/src"
mkdir -p "$WORK/src" "$WORK/dist" "$WORK/user"
git -C "$ROOT" ls-files -z --cached --others --exclude-standard \
  | (cd "$ROOT" && tar --null -T - -cf -) | tar -C "$WORK/src" -xf -

"$PYTHON" -m venv "$WORK/venv"
VPY="$WORK/venv/bin/python"

say "pip wheel --no-deps (isolated build, setuptools from build-system.requires)"
"$VPY" -m pip wheel -v --no-deps --disable-pip-version-check "$WORK/src" -w "$WORK/dist" > "$WORK/build.log" 2>&1 \
  || { tail -40 "$WORK/build.log"; fail "the wheel does not build"; }
if grep -E "SetuptoolsDeprecationWarning|BuildBackendWarning|SetuptoolsWarning" "$WORK/build.log"; then
  fail "setuptools warns while building the wheel (see above)"
fi
WHEEL="$(ls "$WORK"/dist/grasp_opt-*.whl)"
BUILT=$SECONDS
say "built $(basename "$WHEEL") ($(du -k "$WHEEL" | cut -f1) KiB)"

say "pip install -c constraints.txt 'WHEEL[all]' into a fresh venv"
# --no-compile: no .pyc for the dependencies up front (about half of this step's time)
"$VPY" -m pip install --no-compile --disable-pip-version-check -c "$ROOT/constraints.txt" "$WHEEL[all]" > "$WORK/install.log" 2>&1 \
  || { tail -40 "$WORK/install.log"; fail "pip install 'WHEEL[all]' failed"; }
INSTALLED=$SECONDS
BIN="$WORK/venv/bin"

cd "$WORK/user"  # no checkout here: everything below comes from the installed wheel
where="$("$VPY" -c 'import grasp_opt, os; print(os.path.dirname(grasp_opt.__file__))')"
case "$where" in "$WORK/venv/"*) ;; *) fail "grasp_opt imported from $where, not from the wheel";; esac

version="$(basename "$WHEEL" | cut -d- -f2)"
[ "$("$BIN/grasp-opt" --version)" = "grasp-opt $version" ] || fail "--version does not print grasp-opt $version"
"$VPY" - "$ROOT" <<'EOF' || fail "package data or metadata missing from the wheel"
import importlib.metadata as md, os, sys
from pathlib import Path
import grasp_opt
from grasp_opt.data import example_names, set_names
root = Path(sys.argv[1])
shipped = sorted(p.relative_to(root / "examples").as_posix() for p in (root / "examples").rglob("*") if p.suffix in (".toml", ".json"))
assert example_names() == shipped, (example_names(), shipped)
assert set_names() == sorted(p.name for p in (root / "benchmarks" / "sets").glob("*.json")), set_names()
dist = md.distribution("grasp-opt")
assert dist.metadata["License-Expression"] == "MIT", dist.metadata["License-Expression"]
assert any(f.name == "LICENSE" for f in dist.files), "no LICENSE in the wheel"
assert (Path(grasp_opt.__file__).parent / "py.typed").is_file(), "no py.typed"
assert grasp_opt.__version__ == md.version("grasp-opt"), (grasp_opt.__version__, md.version("grasp-opt"))
print(f"  {len(shipped)} examples, {len(set_names())} problem sets, LICENSE, py.typed, version {md.version('grasp-opt')}")
EOF

say "grasp-opt examples / motion / regions / plan on packaged examples"
[ "$("$BIN/grasp-opt" examples | wc -l)" -gt 0 ] || fail "grasp-opt examples lists nothing"
# the README's path form (read from the package: no examples/ here) and the example: form
"$BIN/grasp-opt" motion examples/two_finger_lift.toml example:box_on_table example:squeeze_jam | tee motion.txt
grep -q "^examples/two_finger_lift.toml: optimal" motion.txt || fail "motion examples/two_finger_lift.toml"
grep -q "^example:box_on_table: optimal" motion.txt || fail "motion example:box_on_table"
grep -q "^example:squeeze_jam: jam" motion.txt || fail "motion example:squeeze_jam"
"$BIN/grasp-opt" regions example:regions/three_point --out regions.png > regions.txt || fail "regions example:regions/three_point"
[ -s regions.png ] || fail "regions --out wrote no figure"
# --json, not --out: the figures (GIF frames) would take most of this step; regions --out drew one already
"$BIN/grasp-opt" plan example:plan/fig18 --json > plan.json || fail "plan example:plan/fig18"
"$VPY" -c 'import json; assert json.load(open("plan.json"))["success"]' || fail "plan example:plan/fig18 found no plan"

say "grasp-opt bench --suite quick --limit 6 (the lp2d and planning sets, HiGHS default)"
"$BIN/grasp-opt" bench --suite quick --sets lp2d planning --solvers HIGHS --presets default --limit 6 --no-progress --out bench \
  || fail "bench --suite quick"
for name in $("$VPY" -c 'from grasp_opt.bench.suites import SUITES; print(*SUITES["quick"].fixed)'); do
  grep -q "shipped set $name: [1-9]" bench/report.md || fail "bench/report.md does not name the shipped set $name"
  ! grep -q "shipped set $name not found" bench/report.md || fail "shipped set $name not found by the installed wheel"
done
say "passed (build $((BUILT - START)) s, install $((INSTALLED - BUILT)) s, commands $((SECONDS - INSTALLED)) s)"
