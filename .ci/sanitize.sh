#!/usr/bin/env bash
# Build scarapid._core with a sanitizer and run the test suite against it.
#   .ci/sanitize.sh address   AddressSanitizer + UndefinedBehaviorSanitizer (make sanitize)
#   .ci/sanitize.sh thread    ThreadSanitizer, on the threading tests (make tsan)
#   .ci/sanitize.sh KIND build   only the instrumented build (its CMake tree is kept, so a later
#                                run of KIND re-installs it without compiling anything again)
# The interpreter is not instrumented, so the runtime is preloaded; leak checking
# is off because CPython keeps interned objects alive until exit by design.
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:-address}
only=${2:-}
py=.venv/bin/python
site=build/san-$kind/site
rm -rf "$site"
case "$kind" in
  address)
    flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
    # The lane tables' kernels are functions of tens of thousands of statements on local temporaries,
    # whose scope poisoning made most of the build (the two-lane table alone took 23 minutes); their
    # arguments, results, heap and stack arrays stay checked, and the other sources keep the full set
    lane_flags="-fno-sanitize-address-use-after-scope"
    preload="$(gcc -print-file-name=libasan.so):$(gcc -print-file-name=libubsan.so)"
    export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:halt_on_error=1:strict_string_checks=1
    export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
    # the tests marked outside_core spend their time in Python, solvers or process management; the
    # command-line contract and the docstring walk run no compiled code of their own (the former
    # re-spawns the interpreter per case under the preload), the interval evaluator is pure Python, and
    # the document checks re-run the report's sections, whose compiled calls the module tests make:
    # the plain run covers them
    tests=(tests -m "not codegen and not outside_core" --ignore=tests/test_cli_contract.py --ignore=tests/test_docstrings.py
           --ignore=tests/test_ngamsom_intervals.py --ignore=tests/test_docs.py --ignore=tests/test_readme.py) ;;
  thread)
    flags="-fsanitize=thread -fno-omit-frame-pointer"
    lane_flags=""
    preload="$(gcc -print-file-name=libtsan.so)"
    # .ci/tsan.supp names the uninstrumented third-party libraries (Arrow, OpenBLAS) whose own
    # synchronisation TSan cannot see. The lock-order detector is off: Arrow's jemalloc takes all its
    # arena locks at fork, more than the detector's table holds, and TSan stops with a CHECK failure.
    export TSAN_OPTIONS="halt_on_error=1:report_signal_unsafe=0:detect_deadlocks=0:suppressions=$PWD/.ci/tsan.supp"
    # the tests that start threads (batches split over threads, the GIL released, concurrent
    # writers); the bad-input cases and the docstring walk match "batch" by name only and run on one thread
    tests=(tests -m "not codegen" -k "thread or batch or gil or concurr" --ignore=tests/test_bad_inputs.py
           --ignore=tests/test_docstrings.py) ;;
  *) echo "usage: $0 address|thread" >&2; exit 2 ;;
esac
# Every SIMD table instantiates every kernel once more and the instrumented builds are slow, so
# ASan takes the scalar table and the two-lane one (the lane code is one template for every
# width); TSan, which looks at threads only, the scalar table.
isas=sse2
[ "$kind" = thread ] && isas=""
$py -m pip -q --disable-pip-version-check install --no-build-isolation --no-deps --target "$site" \
  -Cbuild-dir="build/san-$kind/cmake" -Ccmake.build-type=RelWithDebInfo \
  -Ccmake.define.CMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -Ccmake.define.SCARAPID_ISAS="$isas" \
  -Ccmake.define.SCARAPID_SANITIZER_FLAGS="$flags" -Ccmake.define.SCARAPID_LANE_FLAGS="$lane_flags" .
if [ "$only" = build ]; then echo "sanitizer: $kind build in $site"; exit 0; fi
log=build/san-$kind/report.txt
# reports go to files of their own: pytest captures stderr, and a halted process loses what it captured
reports=build/san-$kind/reports
rm -rf "$reports" && mkdir -p "$reports"
for var in ASAN_OPTIONS UBSAN_OPTIONS TSAN_OPTIONS; do
  if [ -n "${!var:-}" ]; then export "$var=${!var}:log_path=$PWD/$reports/$kind"; fi
done
echo "sanitizer: $kind ($flags)"
# the instrumented suite is one process per core (pytest-xdist, whole files per worker); each
# worker inherits the preload and writes its reports to files of its own (log_path adds the pid)
workers=()
if $py -c "import xdist" 2>/dev/null && [ "$(nproc)" -gt 1 ]; then workers=(-n "$(nproc)" --dist loadfile); fi
set +e  # a failing run must still reach the report check below
LD_PRELOAD="$preload" PYTHONPATH="$PWD/$site" $py -m pytest -q -p no:cacheprovider "${workers[@]}" "${tests[@]}" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
if [ -n "$(ls -A "$reports")" ] || grep -qE "ERROR: (AddressSanitizer|ThreadSanitizer)|runtime error:|WARNING: ThreadSanitizer" "$log"; then
  cat "$reports"/* 2>/dev/null | head -200 >&2
  echo "sanitizer $kind: reports found (see $log and $reports/)" >&2
  exit 1
fi
echo "sanitizer $kind: zero reports"
exit "$status"
