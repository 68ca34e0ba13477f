#!/usr/bin/env bash
# A plain install as a user gets it: build the sdist and a wheel from it (python -m build, isolated),
# install the wheel into a fresh virtual environment WITHOUT CasADi (and without the lmi extra),
# and run `scarapid info`, a scenario and `scarapid report` from outside the source tree.
#   .ci/wheel.sh             both halves in a temporary directory (make wheel-check)
#   .ci/wheel.sh build DIR   the sdist and the wheel into DIR, with the checks of their contents
#   .ci/wheel.sh check DIR   the plain install of DIR's wheel (.ci/run tests that wheel in between)
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
mode=${1:-all}
case "$mode" in all|build|check) ;; *) echo "usage: $0 [build DIR | check DIR]" >&2; exit 2 ;; esac
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ "$mode" = all ]; then out=$work/out; else out=${2:?"usage: $0 $mode DIR"}; mkdir -p "$out"; out=$(cd "$out" && pwd); fi
start=$(date +%s)
py=${PYTHON:-python3}

# pip's own messages go to a file, shown only when it fails
pip_install() { "$1" -m pip -q --disable-pip-version-check install "${@:2}" 2> "$work/pip.err" || { cat "$work/pip.err" >&2; return 1; }; }

tools=$out/tools
if [ "$mode" != check ]; then
touch "$work/marker"
rm -rf "$out/dist" "$tools"
$py -m venv "$tools"
pip_install "$tools/bin/python" build auditwheel mypy
"$tools/bin/python" -m build --outdir "$out/dist" "$src" > "$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
sdist=$(ls "$out"/dist/*.tar.gz)
wheel=$(ls "$out"/dist/*.whl)
echo "wheel: built $(basename "$sdist") and $(basename "$wheel") ($(du -k "$wheel" | cut -f1) KiB) in $(( $(date +%s) - start )) s"
written=$(find "$src" -newer "$work/marker" -not -path "$src/.git/*" -not -path "$src/.venv/*" -not -path "$out" -not -path "$out/*" \
           -not -path "$src/build" -not -path "$src/build/san-*" | head -5)  # (.ci/run's wheel and sanitizer builds)
if [ -n "$written" ]; then echo "wheel: python -m build wrote into the source tree: $written" >&2; exit 1; fi
"$tools/bin/python" - "$wheel" "$sdist" <<'PY'
import sys, tarfile, zipfile
wheel, sdist = sys.argv[1:]
names = zipfile.ZipFile(wheel).namelist()
assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names), "LICENSE missing from the wheel"
assert "scarapid/MANIFEST.json" in names, "the manifest is missing from the wheel"
assert "scarapid/py.typed" in names and "scarapid/_core.pyi" in names, "py.typed or the stub of _core is missing"
meta = zipfile.ZipFile(wheel).read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
requires = [line for line in meta.splitlines() if line.startswith("Requires-Dist:")]
runtime = [r for r in requires if "extra ==" not in r]
assert not any("casadi" in r for r in runtime), f"CasADi must not be a runtime dependency: {runtime}"
assert "License-Expression: MIT" in meta and "Author: scarapid developers" in meta
members = tarfile.open(sdist).getnames()
for need in ("LICENSE", "CHANGELOG.md", "generated/MANIFEST.json", "CMakeLists.txt", "src/cpp/kernel.cpp"):
    assert any(m.endswith("/" + need) for m in members), f"{need} missing from the sdist"
print(f"wheel: metadata ok ({len(runtime)} runtime requirements, no CasADi); LICENSE in wheel and sdist")
PY
if "$tools/bin/auditwheel" show "$wheel" > "$work/auditwheel.txt" 2>&1; then
  echo "wheel: auditwheel show: $(tr -s ' \n' ' ' < "$work/auditwheel.txt" | cut -c1-200)"
else
  echo "wheel: auditwheel show did not run: $(head -1 "$work/auditwheel.txt")"
fi
[ "$mode" = build ] && { echo "wheel: $(basename "$wheel") is in $out/dist"; exit 0; }
fi
sdist=$(ls "$out"/dist/*.tar.gz)
wheel=$(ls "$out"/dist/*.whl)

$py -m venv "$work/user"
pip_install "$work/user/bin/python" "$wheel"
echo "wheel: a fresh environment with the wheel and its dependencies takes $(du -sm "$work/user" | cut -f1) MiB"
cd "$work"  # outside the source tree: nothing can be imported from it
if "$work/user/bin/python" -c "import casadi" 2>/dev/null; then echo "wheel: CasADi got installed" >&2; exit 1; fi
if "$work/user/bin/python" -c "import cvxpy" 2>/dev/null; then echo "wheel: cvxpy got installed" >&2; exit 1; fi
"$work/user/bin/python" -c "import scarapid, sys; assert not scarapid.__file__.startswith('$src/'), scarapid.__file__"
"$work/user/bin/scarapid" info > info.txt
grep -q "generated with CasADi" info.txt && grep -q "installed CasADi: none" info.txt
"$work/user/bin/scarapid" info --json | "$work/user/bin/python" -c "import json, sys; d = json.load(sys.stdin); assert d['casadi_installed'] is None and d['casadi_matches'] is None, d"
"$work/user/bin/scarapid" run --preset zhang --json > run.json
"$work/user/bin/python" -c "import json; m = json.load(open('run.json'))['metrics']; assert m['e_tf_mm'] > 0 and m['J_mm2'] > 0; print(f\"wheel: scarapid run --preset zhang: |e(t_f)| = {m['e_tf_mm']:.4g} mm, J = {m['J_mm2']:.4g} mm^2\")"
# a user's type checker sees the installed package's types (py.typed, _core.pyi), not Any
cat > typed_use.py <<'PY'
import scarapid

arm = scarapid.model("zhang")
reveal_type(arm.mass_matrix([0.1, 0.5]))
reveal_type(scarapid.load_scenario({"arm": {"model": "zhang"}}).run().metrics)
wrong: str = arm.simulate([0.0, 0.1], [0.0, 0.0, 0.0, 0.0]).t
PY
"$tools/bin/python" -m mypy --strict --no-incremental --python-executable "$work/user/bin/python" typed_use.py > mypy.txt 2>&1 && { echo "wheel: mypy accepted a wrong type" >&2; cat mypy.txt >&2; exit 1; }
grep -q 'Revealed type is "numpy.ndarray\[.*numpy.dtype\[numpy.float64\]\]"' mypy.txt && grep -q 'typed_use.py:6: error: Incompatible types in assignment' mypy.txt && test "$(grep -c error: mypy.txt)" = 1 || { echo "wheel: mypy on a user's script did not see scarapid's types:" >&2; cat mypy.txt >&2; exit 1; }
echo "wheel: mypy --strict on a user's script sees the installed types ($(grep -o 'Revealed type is "[^"]*"' mypy.txt | head -1 | cut -c18-))"
"$work/user/bin/scarapid" report --out "$work/results" 2> report.err > report.out || { echo "wheel: scarapid report failed:" >&2; cat report.err report.out >&2; exit 1; }
grep -q "scarapid: note: the LMI certificate of the Ngamsom section was skipped" report.err
grep -q "scarapid: note: the continuum certificate of the Ngamsom section was skipped" report.err
grep -q "LMI skipped (cvxpy and clarabel not installed" "$work/results/report.md"
grep -q "| skipped (cvxpy and clarabel not installed" "$work/results/report.md"
test -s "$work/results/metrics.json" && test -s "$work/results/zhang_error.png"
echo "wheel: scarapid report --out wrote $(ls "$work/results" | wc -l) files; the LMI and the continuum certificate skipped with their notes"
echo "wheel: all checks passed in $(( $(date +%s) - start )) s"
