#!/bin/sh
# bench_peers.sh BUILD VENV_PYTHON — issue 16's peer measurements (`make bench-peers`): cvr's
# raster against Mesa llvmpipe through OSMesa (bench_osmesa, same process, LP_NUM_THREADS=1, 2;
# then one CPU each: the process pinned to CPU 0, LP_NUM_THREADS=0 and 1, the lower ratio),
# cvr's views (bench_cvr: new view, transfer-function re-render, multi-pass, per method) against
# VTK's vtkProjectedTetrahedraMapper and the exact oracle against VTK's unstructured-grid ray
# caster (bench_vtk.py), on the NASA grids; then issue 16's goals, each with its measured ratio
# and "met" or "NOT met". Everything is measured in this one run on this machine.
B=${1:-build}; PY=${2:-$B/peers-venv/bin/python}
D=${CVR_DATA:-../shared/data}
T=$B/peers/results.txt
model=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
echo "machine: $model, $(nproc) cores online, $(date -u '+%Y-%m-%d %H:%M UTC')"
: > "$T"
echo "== raster: cvr against Mesa llvmpipe (OSMesa), tools/bench/bench_raster.c's stream, 512x512 RGBA8, SA,MSA"
for t in 1 2; do
  LP_NUM_THREADS=$t "$B/peers/bench_osmesa" $t | tee -a "$T" || echo "OSMesa: not measured: bench_osmesa failed ($t threads)"
done
# llvmpipe's "1 thread" (LP_NUM_THREADS=1) keeps ~1.5 CPUs busy (the calling thread does vertex
# work and binning while its rasterizer thread shades: "CPUs busy" above), so one CPU each is
# measured as well, the whole process pinned to CPU 0; LP_NUM_THREADS=0 (no rasterizer thread)
# and 1 (both threads on the one CPU) are both run and the summary takes the lower ratio.
if command -v taskset >/dev/null 2>&1; then
  for lp in 0 1; do
    LP_NUM_THREADS=$lp taskset -c 0 "$B/peers/bench_osmesa" 1 | tee -a "$T" || echo "OSMesa: not measured: bench_osmesa failed (pinned, LP_NUM_THREADS=$lp)"
  done
else
  echo "OSMesa one CPU each: not measured (no taskset)"
fi
# The views and VTK take turns, two passes each (cvr, VTK, cvr, VTK), and every figure on either
# side is the better of its two passes: the machine's speed drifts (by up to 2x over minutes
# here), and the same treatment for both keeps the ratios fair.
V=$B/peers/views.txt
: > "$V"
cvr_views() {
  for g in bluntfin:100 post:153; do
    name=${g%%:*}; fn=${g#*:}
    [ -r "$D/${name}xyz.bin" ] || continue
    "$B/peers/bench_cvr" "$D/${name}xyz.bin" "$D/${name}q.bin" "$fn" "$name" >> "$V" || echo "   $name: bench_cvr failed"
  done
}
vtk_views() {
  if [ ! -x "$PY" ]; then echo "VTK: not measured: no venv python at $PY"; return; fi
  o=$("$PY" tools/peers/bench_vtk.py "$D" bluntfin:100 post:153 2>/dev/null) || true
  [ -n "$o" ] && echo "$o" || echo "VTK: not measured: bench_vtk.py printed nothing"
}
cvr_views
v1=$(vtk_views)
cvr_views
v2=$(vtk_views)
# VTK's lines: the better (smaller time, field 4) of the two passes for each kind and grid.
vout=$(printf '%s\n%s\n' "$v1" "$v2" | awk '
  /^vtk-/ { k = $1 " " $2; if (!(k in best) || $4 + 0 < t[k]) { best[k] = $0; t[k] = $4 + 0 }; if (!(k in seen)) { seen[k] = 1; order[++n] = k }; next }
  NF && !($0 in shown) { shown[$0] = 1; print }
  END { for (i = 1; i <= n; i++) print best[order[i]] }')
echo "$vout" | grep '^vtk-' >> "$T"
echo "== views: cvr (tools/peers/bench_cvr.c: library timings, median of 7 turns of 2 degrees, 512x512, u8;"
echo "   the better of two passes, in turn with VTK's)"
echo "   new = sort + structures + render; tf = redraw after a TF change; mp = multi-pass redraw; mpnew = multi-pass new view"
for g in bluntfin post; do
  [ -r "$D/${g}xyz.bin" ] || echo "   $g: not measured: $D/${g}xyz.bin missing"
done
awk '
  function lo(a, b) { return (a == "" || b + 0 < a + 0) ? b : a }
  /^cvr-view/ { k = $2 " " $3 " " $4; if (!(k in seen)) { seen[k] = 1; order[++n] = k }
                nv[k] = lo(nv[k], $5); tf[k] = lo(tf[k], $6); mp[k] = lo(mp[k], $7); mpv[k] = lo(mpv[k], $8); next }
  { other[++m] = $0 }
  END { for (i = 1; i <= m; i++) if (!(other[i] in shown)) { shown[other[i]] = 1; print other[i] }
        for (i = 1; i <= n; i++) { k = order[i]; print "cvr-view", k, nv[k], tf[k], mp[k], mpv[k] } }' "$V" | tee -a "$T" | awk '
    /^cvr-view/ { printf "   %-8s %-11s %d thr: new %.4f s (%5.1f fps)  tf %.4f s (%5.1f fps)", $2, $3, $4, $5, 1 / $5, $6, 1 / $6;
                  if ($7 > 0) printf "  mp %.4f s (%4.1f fps)  mpnew %.4f s (%4.1f fps)", $7, 1 / $7, $8, 1 / $8; printf "\n"; next }
    { print "   " $0 }'
echo "== projected tetrahedra: VTK vtkProjectedTetrahedraMapper (median re-render after a 2-degree turn, context creation excluded;"
echo "   the better of two passes)"
echo "$vout" | grep '^VTK: not measured' | sed 's/^/   /'
echo "$vout" | grep '^vtk-pt' | while read -r _ name fn vs cells tets win ver; do
  grep "^cvr-view $name .* 2 " "$T" | while read -r _ _ m _ nv tf _ _; do
    awk -v n="$name" -v m="$m" -v v="$vs" -v c="$nv" -v t="$tf" -v cells="$cells" -v tets="$tets" -v w="$win" -v ver="$ver" \
      'BEGIN { printf "peer pt %-8s (%d cells, VTK %d tets): VTK %s PT (%s) %.3f s | cvr %-11s 2 thr new view %.4f s x%.1f, tf re-render %.4f s x%.1f\n", n, cells, tets, ver, w, v, m, c, v / c, t, v / t }'
  done
done
echo "== ray casting: VTK vtkUnstructuredGridVolumeRayCastMapper (float Bunyk, median of 3 turns, better of two passes) against cvr's exact oracle"
echo "   (cvr raycast --threads 2, 512x512, time from --stats, best of 2)"
echo "$vout" | grep '^vtk-rc' | while read -r _ name fn vs; do
  best=""
  for i in 1 2; do
    s=$("$B/cvr" raycast --xyz "$D/${name}xyz.bin" --q "$D/${name}q.bin" --function "$fn" --threads 2 --size 512x512 \
        -o "$B/peers/$name-oracle.exr" --stats 2>&1 | awk '/^rays / { for (i = 1; i < NF; i++) if ($i == "time") print $(i + 1) }')
    [ -n "$s" ] || continue
    best=$(awk -v a="$best" -v b="$s" 'BEGIN { if (a == "" || b < a) print b; else print a }')
  done
  if [ -z "$best" ]; then echo "   $name oracle: cvr raycast failed"; continue; fi
  echo "cvr-oracle $name $best" >> "$T"
  awk -v n="$name" -v f="$fn" -v v="$vs" -v c="$best" \
    'BEGIN { printf "peer rc %-8s fn %d: VTK UG ray cast %.3f s | cvr oracle (exact, double) %.3f s | VTK/cvr x%.2f\n", n, f, v, c, v / c }'
done
echo "== issues 16 and 32's goals on this machine (2 threads unless said)"
awk '
  function verdict(x, goal) { return x >= goal ? "met" : "NOT met" }
  /^peer raster/ { s = $0; sub(/^peer raster ~ */, "", s); px = s + 0; sub(/^[0-9]+ px, /, "", s); thr = s + 0
                   for (i = 1; i <= NF; i++) if ($i == "cvr/llvmpipe") x = substr($(i + 1), 2) + 0
                   if ($0 ~ /pinned to 1 CPU/) { if (!(px in p1) || x < p1[px]) p1[px] = x } else r[px, thr] = x }
  /^cvr-view/ && $4 == 2 { nv[$2, $3] = $5; tf[$2, $3] = $6; mp[$2, $3] = $7; mpv[$2, $3] = $8; grids[$2] = 1 }
  /^vtk-pt/ { pt[$2] = $4 }
  /^vtk-rc/ { rc[$2] = $4 }
  /^cvr-oracle/ { or[$2] = $3 }
  END {
    for (px = 20; px >= 8; px -= 12)
      if ((px, 1) in r) printf "  raster %2d px, 1 thread, vs llvmpipe LP_NUM_THREADS=1 (~1.5 CPUs busy): x%.2f (goal x4): %s\n", px, r[px, 1], verdict(r[px, 1], 4)
    for (px = 20; px >= 8; px -= 12)
      if (px in p1) printf "  raster %2d px, one CPU each (pinned), vs llvmpipe (the lower ratio of LP_NUM_THREADS=0 and 1): x%.2f (goal x4): %s\n", px, p1[px], verdict(p1[px], 4)
    n = split("bluntfin post", gl, " ")
    for (k = 1; k <= n; k++) {
      g = gl[k]
      if (!(g in grids)) { printf "  %s: not measured\n", g; continue }
      if (g in pt) printf "  %-8s incoherent new view vs VTK PT: x%.1f (goal x20): %s\n", g, pt[g] / nv[g, "incoherent"], verdict(pt[g] / nv[g, "incoherent"], 20)
      else printf "  %-8s incoherent new view vs VTK PT: VTK not measured\n", g
      printf "  %-8s incoherent multi-pass render: %.1f fps (goal 10): %s; multi-pass new view %.1f fps\n", g, 1 / mp[g, "incoherent"], verdict(1 / mp[g, "incoherent"], 10), 1 / mpv[g, "incoherent"]
      printf "  %-8s depthless new view: %.1f fps (goal 60): %s\n", g, 1 / nv[g, "depthless"], verdict(1 / nv[g, "depthless"], 60)
      if (g == "bluntfin") printf "  %-8s incoherent TF re-render: %.1f fps (goal 60, issue 32): %s\n", g, 1 / tf[g, "incoherent"], verdict(1 / tf[g, "incoherent"], 60)
      if ((g in rc) && (g in or)) printf "  %-8s oracle vs VTK UG ray cast: x%.2f faster (goal x2, issue 32; x1.5 issue 16): %s\n", g, rc[g] / or[g], verdict(rc[g] / or[g], 2)
      else printf "  %-8s oracle vs VTK UG ray cast: not measured\n", g
    }
  }' "$T"
echo "(raw lines: $T)"
