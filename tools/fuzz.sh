#!/bin/sh
# fuzz.sh — runs the libFuzzer harnesses of tests/fuzz/ (issue 13). `make fuzz` and `make fuzz-long`
# build them (clang, -fsanitize=fuzzer,address,undefined, against a library built the same way in
# build-fuzz/) and call `fuzz.sh run`.
#
#   fuzz.sh run BUILD SECONDS [NAME...]   run each harness BUILD/fuzz/fuzz_NAME (all when no NAME)
#                                         for SECONDS over its seeds; write BUILD/fuzz-summary.txt
#   fuzz.sh seeds BUILD                   write the seed corpora tests/fuzz/corpus/NAME/ again
#                                         (BUILD/fuzz/gen_corpus; see tests/fuzz/gen_corpus.c)
#
# run: each harness gets a fresh scratch corpus BUILD/fuzz-run/NAME/corpus (new inputs go there,
# never into the repo), read-only seeds from tests/fuzz/corpus/NAME/ and tests/fuzz/crashers/NAME/
# (so a crasher that crashes again is found at once), the dictionary tests/fuzz/dict/NAME.dict
# when there is one, and the libFuzzer options -max_total_time=SECONDS -rss_limit_mb=2048
# -malloc_limit_mb=512 (under the harnesses' small limits no single allocation comes near it, so
# one that does is caught where it is made, not blamed on a later input by the RSS check)
# -timeout=10 -detect_leaks=1 -print_final_stats=1, and -seed=$FUZZ_SEED when it is set (CI's
# smoke run fixes the seed, so it retraces the same mutations rather than new ones each time). A crash (sanitizer report, abort on a
# contract violation), leak, timeout or out-of-memory is a finding: its input is copied to
# $FUZZ_CRASHERS/NAME/ (default tests/fuzz/crashers), the report's top is printed, and the
# script exits 1 after running the other harnesses. The summary gives per harness the seconds,
# executions, exec/s, coverage (libFuzzer's cov: edges and ft: features at the end) and findings;
# the full log is BUILD/fuzz-run/NAME/log.
set -u

usage() {
    echo "usage: fuzz.sh run BUILD SECONDS [NAME...] | fuzz.sh seeds BUILD" >&2
    exit 2
}

[ $# -ge 2 ] || usage
cmd=$1
build=$2
shift 2

case $cmd in
seeds)
    gen=$build/fuzz/gen_corpus
    [ -x "$gen" ] || { echo "fuzz.sh: $gen is missing (make fuzz builds it)" >&2; exit 2; }
    "$gen" tests/fuzz/corpus data || exit 1
    echo "fuzz.sh: seeds written to tests/fuzz/corpus ($(find tests/fuzz/corpus -type f | wc -l) files, $(du -sk tests/fuzz/corpus | cut -f1) KiB)"
    exit 0
    ;;
run) ;;
*) usage ;;
esac

[ $# -ge 1 ] || usage
secs=$1
shift
case $secs in '' | *[!0-9]*) echo "fuzz.sh: SECONDS must be a number, not '$secs'" >&2; exit 2 ;; esac
names="$*"
if [ -z "$names" ]; then
    for f in tests/fuzz/fuzz_*.c; do
        n=${f##*/fuzz_}
        names="$names ${n%.c}"
    done
fi
crashers=${FUZZ_CRASHERS:-tests/fuzz/crashers}
run=$build/fuzz-run
summary=$build/fuzz-summary.txt
rm -rf "$run"
mkdir -p "$run"

sym=$(command -v llvm-symbolizer || command -v llvm-symbolizer-14 || true)
[ -n "$sym" ] && ASAN_SYMBOLIZER_PATH=$sym && export ASAN_SYMBOLIZER_PATH
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export ASAN_OPTIONS UBSAN_OPTIONS

# one value of libFuzzer's final stats ("stat::NAME: VALUE")
stat() { sed -n "s/^stat::$1: *\([0-9][0-9]*\).*/\1/p" "$2" | tail -n 1; }

printf '%-12s %7s %11s %8s %6s %7s %7s  %s\n' harness seconds executions exec/s cov ft corpus findings > "$summary.tmp"
# one harness: its log, its findings, its summary row ($run/NAME.row); status 1 on a finding
fuzz_one() {
    n=$1
    rc_one=0
    bin=$build/fuzz/fuzz_$n
    if [ ! -x "$bin" ]; then
        echo "fuzz.sh: $bin is missing (make fuzz builds every tests/fuzz/fuzz_*.c)" >&2
        echo "$n ? ? ? ? ? ? missing" > "$run/$n.row"
        return 1
    fi
    work=$run/$n
    mkdir -p "$work/corpus" "$work/artifacts"
    set -- "$work/corpus"
    [ -d "tests/fuzz/corpus/$n" ] && set -- "$@" "tests/fuzz/corpus/$n"
    [ -d "$crashers/$n" ] && [ -n "$(ls -A "$crashers/$n" 2>/dev/null)" ] && set -- "$@" "$crashers/$n"
    dict=
    [ -f "tests/fuzz/dict/$n.dict" ] && dict="-dict=tests/fuzz/dict/$n.dict"
    echo "== fuzz_$n: ${secs}s"
    t0=$(date +%s)
    # shellcheck disable=SC2086
    "$bin" -max_total_time="$secs" -rss_limit_mb=2048 -malloc_limit_mb=512 -timeout=10 -detect_leaks=1 -print_final_stats=1 \
        ${FUZZ_SEED:+-seed=$FUZZ_SEED} -artifact_prefix="$work/artifacts/" $dict "$@" > "$work/log" 2>&1
    rc=$?
    t1=$(date +%s)
    execs=$(stat number_of_executed_units "$work/log")
    rate=$(stat average_exec_per_sec "$work/log")
    cov=$(sed -n 's/.* cov: \([0-9][0-9]*\) ft: \([0-9][0-9]*\).*/\1 \2/p' "$work/log" | tail -n 1)
    [ -n "$cov" ] || cov="? ?"
    units=$(find "$work/corpus" -type f | wc -l)
    findings=
    for a in "$work"/artifacts/crash-* "$work"/artifacts/leak-* "$work"/artifacts/timeout-* "$work"/artifacts/oom-*; do
        [ -f "$a" ] || continue
        mkdir -p "$crashers/$n"
        cp "$a" "$crashers/$n/"
        findings="$findings ${a##*/}"
    done
    if [ $rc -ne 0 ] || [ -n "$findings" ]; then
        rc_one=1
        [ -n "$findings" ] || findings=" exit-status-$rc"
        echo "fuzz_$n: FINDING:$findings (rc $rc; input copied to $crashers/$n/; log $work/log)"
        # the report's top: the sanitizer's or the harness's first lines and the top frames
        grep -m 1 -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|cvr fuzz:|SUMMARY:' "$work/log" | sed 's/^/  /'
        grep -E '^ +#[0-9]+ ' "$work/log" | grep -v -E '__sanitizer|__asan|fuzzer::|libc\.so|nptl/|sysdeps/|csu/|in abort|in raise|in main |in _start|in LLVMFuzzerTestOneInput' |
            head -n 5 | sed 's/^/  /'
    fi
    printf '%-12s %7s %11s %8s %6s %7s %7s  %s\n' "$n" $((t1 - t0)) "${execs:-?}" "${rate:-?}" \
        "${cov% *}" "${cov#* }" "$units" "${findings:- none}" > "$run/$n.row"
    return $rc_one
}

# FUZZ_JOBS harnesses at a time (default 1); each still runs SECONDS. Rows in name order.
jobs=${FUZZ_JOBS:-1}
case $jobs in '' | *[!0-9]* | 0) jobs=1 ;; esac
fail=0
start_all=$(date +%s)
running=0
for n in $names; do
    ( fuzz_one "$n" ) > "$run/$n.out" 2>&1 && : > "$run/$n.ok" &
    running=$((running + 1))
    if [ $running -ge $jobs ]; then wait; running=0; fi
done
wait
for n in $names; do
    cat "$run/$n.out"
    [ -f "$run/$n.ok" ] || fail=1
    cat "$run/$n.row" >> "$summary.tmp" 2>/dev/null || { echo "$n ? ? ? ? ? ? no-row" >> "$summary.tmp"; fail=1; }
done
end_all=$(date +%s)
echo "total: $((end_all - start_all)) s, $secs s per harness, $(date -u +%Y-%m-%dT%H:%M:%SZ)" >> "$summary.tmp"
mv "$summary.tmp" "$summary"
echo "== fuzz summary ($summary)"
cat "$summary"
if [ $fail -ne 0 ]; then
    echo "fuzz: FINDINGS (inputs in $crashers/; tests/test_crashers.c replays them)"
    exit 1
fi
echo "fuzz: no findings"
