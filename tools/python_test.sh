#!/bin/sh
# python_test.sh BUILD — the Python package's tests (python/tests, pytest) against BUILD/libcvr.so
# and BUILD/cvr; run by `make test` after the cmocka tests. Skips, with one line saying why, when
# no python3 has numpy and pytest (Debian: python3-numpy python3-pytest; .ci/run installs them)
# or when BUILD is a sanitizer build (its runtime must be the first thing in the process, which
# python3 is not). CVR_REQUIRE_PYTHON=1 (set by .ci/run) turns the first skip into a failure.
# PYTHON=/path/to/python3 picks the interpreter (only that one); else the first of python3,
# /usr/bin/python3 that has both modules.
set -u
build=${1:-build}
lib="$build/libcvr.so"
py=""
for cand in ${PYTHON:-python3 /usr/bin/python3}; do
    command -v "$cand" >/dev/null 2>&1 || continue
    if "$cand" -c 'import numpy, pytest' >/dev/null 2>&1; then py=$cand; break; fi
done
if [ -z "$py" ]; then
    echo "python: skipped (no python3 with numpy and pytest; Debian: apt-get install python3-numpy python3-pytest)"
    [ "${CVR_REQUIRE_PYTHON:-0}" = 1 ] && { echo "python: CVR_REQUIRE_PYTHON=1: failing"; exit 1; }
    exit 0
fi
if [ ! -f "$lib" ]; then echo "python: $lib not built"; exit 1; fi
if nm -D "$lib" 2>/dev/null | grep -q '__asan_\|__tsan_\|__ubsan_\|__msan_'; then
    echo "python: skipped ($lib is a sanitizer build, which python3 cannot load)"
    exit 0
fi
case "$build" in /*) abs=$build ;; *) abs=$(pwd)/$build ;; esac
echo "python: $py -m pytest python/tests (numpy $("$py" -c 'import numpy; print(numpy.__version__)'), $lib)"
# T2: pytest's tmp_path folders go under a folder of ours in $TMPDIR, removed after (pytest's own
# default keeps the last three runs' folders in $TMPDIR/pytest-of-USER)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/cvr-pytest.XXXXXX") || exit 1
CVR_LIBRARY="$abs/libcvr.so" CVR_BUILD="$abs" PYTHONDONTWRITEBYTECODE=1 \
    "$py" -m pytest -q -p no:cacheprovider --basetemp="$tmp/t" python/tests
rc=$?
rm -rf "$tmp"
exit $rc
