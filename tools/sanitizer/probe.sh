#!/bin/sh
# probe.sh — which kinds of bug gcc's and clang's ASan + UBSan each stop at, with the flags of
# `make sanitize` (tools/sanitizer/ub_probe.c, one bug per case). The measurement behind CI's
# choice of clang's sanitizer run (docs/reliability.md, "Sanitizers"). Usage: probe.sh
set -u
cd "$(dirname "$0")"
t=$(mktemp -d "${TMPDIR:-/tmp}/cvr-probe.XXXXXX") || exit 1
trap 'rm -rf "$t"' EXIT
flags="-g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
names="null+offset null+0 pointer-wrap signed-overflow shift div-by-zero double->int float->ushort misaligned heap-oob stack-oob global-oob in-struct-bounds use-after-free bool-load vla-bound memcpy-null"
for cc in gcc clang; do
    # shellcheck disable=SC2086
    $cc -std=c11 -w $flags -o "$t/$cc" ub_probe.c || { echo "probe.sh: $cc failed to build"; exit 1; }
done
printf '%-3s %-17s %-6s %-6s\n' case kind gcc clang
k=1; ng=0; nc=0
for n in $names; do
    g=-; c=-
    ASAN_OPTIONS=detect_leaks=0 "$t/gcc" $k >/dev/null 2>&1 || { g=stops; ng=$((ng + 1)); }
    ASAN_OPTIONS=detect_leaks=0 "$t/clang" $k >/dev/null 2>&1 || { c=stops; nc=$((nc + 1)); }
    printf '%-3s %-17s %-6s %-6s\n' $k "$n" $g $c
    k=$((k + 1))
done
echo "stops at: gcc $ng of $((k - 1)), clang $nc of $((k - 1)) ($(gcc -dumpfullversion), $(clang --version | head -n 1))"
