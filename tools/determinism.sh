#!/bin/sh
# determinism.sh — builds cvr with gcc and clang at -O0 and -O3 side by side and checks that
# the same inputs give the same bytes: a raster scene (data/scenes/pipeline.txt), renders of
# synthetic grids with every method, and the blunt fin when the NASA files are present.
# Also compares 1 thread against 2, and the SSE2 kernels against the portable C paths (a gcc
# build with __SSE2__ undefined) and the AVX2 paths taken at run time against SSE2 (a build with
# CVR_NO_AVX2), and a study's table for --jobs 1 and 2 (timing columns cut).
# Exit status 0 when all outputs are identical. DET_JOBS (default: one per core) jobs are checked
# at a time, each over all twelve builds and thread counts (the same comparisons as one at a time).
set -eu
cd "$(dirname "$0")/.."
OUT=build-determinism/out
rm -rf "$OUT"; mkdir -p "$OUT"
# '+' separates options within one configuration
# (gcc -O2 -DCVR_NO_AVX2: the SSE2 paths where the others take the AVX2 ones at run time, raster R27)
configs="gcc:-O0 gcc:-O3 clang:-O0 clang:-O3 gcc:-O2+-U__SSE2__ gcc:-O2+-DCVR_NO_AVX2"
par=${DET_JOBS:-$(nproc 2>/dev/null || echo 1)}
case $par in '' | *[!0-9]* | 0) par=1 ;; esac
for c in $configs; do
    cc=${c%%:*}; opt=${c#*:}
    make -s -j"$par" CC="$cc" OPT="$(echo "$opt" | tr '+' ' ')" BUILD="build-determinism/$cc$opt" build-determinism/$cc$opt/cvr >/dev/null
done
DATA=${CVR_DATA:-../shared/data}
methods=$(build-determinism/gcc-O0/cvr help render | sed -n 's/.*--method \([a-z|-]*\).*/\1/p' | head -1 | tr '|' ' ')
[ -n "$methods" ] || methods="depthless faces-depth"
jobs=""
add() { jobs="$jobs
$1"; }
add "raster data/scenes/pipeline.txt --framebuffer both -o @.png"
add "raster data/scenes/pipeline.txt --framebuffer f32 -o @.exr"
for m in $methods; do
    case $m in raycast) size=48x40 ;; *) size=96x80 ;; esac
    add "render --grid ogrid:7x17x4 --method $m --size $size --azimuth 25 --elevation 35 -o @.png"
    add "render --grid warped:6x5x4 --method $m --size $size --perspective 40 --azimuth 200 -o @.png"
done
add "render --grid warped:6x5x4 --method incoherent --blend multipass --size 96x80 -o @.png"
add "render --grid ogrid:7x17x4 --method tetra --blend exact --size 96x80 -o @.exr"
# issue 15: the integral vertex rule (libm's erfc and exp through the segment integral)
add "render --grid warped:6x5x4 --method incoherent --vertex-colour integral --size 96x80 -o @.png"
add "render --grid ogrid:7x17x4 --method splat --vertex-colour integral --blend exact --size 96x80 -o @.exr"
add "render --grid warped:6x5x4 --method faces-depth --vertex-colour integral-premul --blend multipass --size 96x80 -o @.png"
add "render --grid ogrid:7x17x4 --method tetra --vertex-colour integral-refined --blend exact --size 96x80 -o @.exr"
# issue 15: fly-through views (a placed eye inside the grid: the oracle's located start, the
# re-entries of the nonconvex ogrid, and a projection method skipping the near cells)
add "raycast --grid ogrid:7x17x4 --eye -0.8,0.07,0.45 --look-at 1,0.2,0.5 --perspective 90 --size 48x40 -o @.exr"
add "render --grid warped:6x5x4 --method incoherent --eye 0.5,0.5,0.5 --look-at 1,0.8,0.6 --perspective 60 --size 96x80 -o @.png"
if [ -r "$DATA/bluntfinxyz.bin" ]; then
    add "render --xyz $DATA/bluntfinxyz.bin --q $DATA/bluntfinq.bin --method faces-depth --size 256x256 -o @.png"
fi
# check_job N JOB: the job under every build and thread count, against the first; one line
check_job() {
    n=$1; job=$2; ref=""
    for c in $configs; do
        for t in 1 2; do
            cc=${c%%:*}; opt=${c#*:}
            ext=$(echo "$job" | sed -n 's/.*@\(\.[a-z]*\).*/\1/p')
            f="$OUT/job$n-$cc$opt-t$t$ext"
            cmd=$(echo "$job" | sed "s|@\.[a-z]*|$f|")
            # shellcheck disable=SC2086
            build-determinism/$cc$opt/cvr $cmd --threads $t >/dev/null || { echo "FAILED TO RUN: $cc$opt t$t ($job)"; return 1; }
            if [ -z "$ref" ]; then ref=$f; elif ! cmp -s "$ref" "$f"; then
                echo "DIFFERENT: $f vs $ref  ($job)"; return 1
            fi
        done
    done
    echo "identical x12 (gcc/clang, -O0/-O3, AVX2/SSE2/portable, 1/2 threads): $job"
}
n=0; running=0
printf '%s\n' "$jobs" > "$OUT/jobs.txt"
while IFS= read -r job; do
    [ -n "$job" ] || continue
    n=$((n + 1))
    ( check_job $n "$job" > "$OUT/job$n.log" 2>&1 || : > "$OUT/job$n.failed" ) &
    running=$((running + 1))
    if [ $running -ge "$par" ]; then wait; running=0; fi
done < "$OUT/jobs.txt"
wait
fail=0
i=1
while [ $i -le $n ]; do
    cat "$OUT/job$i.log"
    [ ! -e "$OUT/job$i.failed" ] || fail=1
    i=$((i + 1))
done
[ $fail -eq 0 ] || exit 1
# A study's table: the same bytes for every build and --jobs 1/2, once the timing columns (names
# ending in _s, rule T4 of src/study/study.c) are cut.
strip_timings() {
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) keep[i] = ($i !~ /_s$/) }
             { out = ""; for (i = 1; i <= NF; i++) if (keep[i]) out = out (out == "" ? "" : ",") $i; print out }' "$1"
}
ref=""
for c in $configs; do
    for j in 1 2; do
        cc=${c%%:*}; opt=${c#*:}
        d="$OUT/study-$cc$opt-j$j"
        build-determinism/$cc$opt/cvr study methods --grid warped:5x4x4 --azimuth 0:90:45 --elevation 20 --size 32x32 \
            --methods incoherent,tetra,splat --jobs $j -o "$d" >/dev/null
        strip_timings "$d/results.csv" > "$d/results-untimed.csv"
        if [ -z "$ref" ]; then ref="$d/results-untimed.csv"; elif ! cmp -s "$ref" "$d/results-untimed.csv"; then
            echo "DIFFERENT: $d/results.csv vs $ref (timing columns excluded)"; exit 1
        fi
    done
done
echo "identical x12 (gcc/clang, -O0/-O3, AVX2/SSE2/portable, --jobs 1/2): cvr study methods (timing columns excluded)"
