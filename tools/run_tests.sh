#!/bin/sh
# run_tests.sh — runs cmocka test binaries for `make test` (and the sanitizer builds): JOBS at a
# time, each with a TMPDIR of its own, and says which left files behind.
#
#   run_tests.sh BUILD JOBS TEST...
#
# Each test binary runs from the project root with CVR_BUILD=BUILD and TMPDIR set to a fresh,
# empty folder $TMPDIR/cvr-tests.XXXXXX/NAME (the caller's TMPDIR, default /tmp); $TEST_WRAP
# (words, e.g. "env ASAN_OPTIONS=...") goes before it. Its output goes to BUILD/test-logs/NAME.log.
# A test that passes but leaves anything in its TMPDIR fails (rule T2: tests clean up after
# themselves, tests/support/testutil.c); the folder is removed after every test either way, so a
# test killed outright (a sanitizer's report ends the process without atexit) leaves nothing.
# A passing test prints one line, a failing one its whole log. At the end: the seconds per test,
# slowest first (also in BUILD/test-times.txt), and the totals. Exit status 1 when any failed.
set -u
if [ "${1:-}" = --one ]; then
    # one test: --one BUILD BASE TEST (called through xargs below)
    build=$2; base=$3; t=$4
    name=${t##*/}
    dir=$base/$name
    log=$build/test-logs/$name.log
    mkdir -p "$dir"
    # T3 (tests/support/thread_watch.c): with $CVR_THREAD_WATCH naming the shim, every test runs
    # under it; an unmarked test that starts a thread fails, a marked one that starts none is noted
    watch=$base/$name.threads
    marked=0
    case " ${CVR_THREADED_TESTS:-} " in *" $name "*) marked=1 ;; esac
    s=$(date +%s.%N)
    if [ -n "${CVR_THREAD_WATCH:-}" ]; then
        # shellcheck disable=SC2086
        CVR_BUILD=$build TMPDIR=$dir LD_PRELOAD=$CVR_THREAD_WATCH CVR_TEST_THREAD_LOG=$watch \
            ${TEST_WRAP:-} "$t" > "$log" 2>&1
    else
        # shellcheck disable=SC2086
        CVR_BUILD=$build TMPDIR=$dir ${TEST_WRAP:-} "$t" > "$log" 2>&1
    fi
    rc=$?
    e=$(date +%s.%N)
    secs=$(awk -v s="$s" -v e="$e" 'BEGIN { printf "%.1f", e - s }')
    left=$(cd "$dir" && ls -A)
    if [ $rc -eq 0 ] && [ -n "$left" ]; then
        echo "run_tests: $name passed but left files in its TMPDIR: $(echo $left | cut -c1-200)" >> "$log"
        rc=99
    fi
    rm -rf "$dir"
    note=""
    if [ -n "${CVR_THREAD_WATCH:-}" ]; then
        if [ $marked -eq 0 ] && [ -s "$watch" ]; then
            echo "run_tests: $name starts threads ($(head -n 1 "$watch")) but its source lacks the marker TU_STARTS_THREADS (tests/support/testutil.h), so make tsan would skip it" >> "$log"
            [ $rc -eq 0 ] && rc=98
        elif [ $marked -eq 1 ] && [ ! -s "$watch" ]; then
            note=" (marked TU_STARTS_THREADS, started no thread in this run)"
        fi
    fi
    if [ $rc -eq 0 ]; then
        echo "ok     $name ($secs s)$note"
    else
        # the whole log in one write, so that two failing tests do not interleave
        { echo "== $name: FAILED (exit $rc, $secs s; log $log)"; sed 's/^/  | /' "$log"; } | cat
    fi
    echo "$secs $rc $name" >> "$base/times"
    exit 0
fi

[ $# -ge 3 ] || { echo "usage: run_tests.sh BUILD JOBS TEST..." >&2; exit 2; }
build=$1; jobs=$2; shift 2
case $jobs in '' | *[!0-9]* | 0) jobs=$(nproc 2>/dev/null || echo 1) ;; esac
mkdir -p "$build/test-logs"
base=$(mktemp -d "${TMPDIR:-/tmp}/cvr-tests.XXXXXX") || exit 1
trap 'rm -rf "$base"' EXIT
: > "$base/times"
start=$(date +%s)
for t in "$@"; do echo "$t"; done | xargs -P "$jobs" -n 1 sh "$0" --one "$build" "$base"
end=$(date +%s)
sort -rn "$base/times" > "$build/test-times.txt"
n=$(wc -l < "$build/test-times.txt")
failed=$(awk '$2 != 0 { print $3 }' "$build/test-times.txt")
echo "== seconds per test, slowest first ($build/test-times.txt):"
head -n 8 "$build/test-times.txt" | awk '{ printf "  %6s s  %s\n", $1, $3 }'
if [ "$n" -ne $# ]; then
    echo "run_tests: $# tests given, $n ran"
    exit 1
fi
if [ -n "$failed" ]; then
    echo "run_tests: $n tests in $((end - start)) s, $jobs at a time; FAILED: $(echo $failed)"
    exit 1
fi
echo "run_tests: $n tests in $((end - start)) s, $jobs at a time; all passed"
