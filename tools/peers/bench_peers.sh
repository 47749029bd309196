#!/bin/sh
# bench_peers.sh BUILD VENV_PYTHON — issue 16's peer measurements (`make bench-peers`): cvr's
# raster against Mesa llvmpipe through OSMesa (bench_osmesa, same process, LP_NUM_THREADS=1, 2),
# and cvr's new view against VTK's vtkProjectedTetrahedraMapper (bench_vtk.py) on the NASA grids,
# printed as one table with the machine.
B=${1:-build}; PY=${2:-$B/peers-venv/bin/python}
D=${CVR_DATA:-../shared/data}
model=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
echo "machine: $model, $(nproc) cores online, $(date -u '+%Y-%m-%d %H:%M UTC')"
echo "== raster: cvr against Mesa llvmpipe (OSMesa), tools/bench/bench_raster.c's stream, 512x512 RGBA8, SA,MSA"
for t in 1 2; do LP_NUM_THREADS=$t "$B/peers/bench_osmesa" $t || echo "OSMesa: not measured: bench_osmesa failed ($t threads)"; done
echo "== projected tetrahedra: VTK vtkProjectedTetrahedraMapper (median re-render after a 2-degree turn) against cvr's new view"
echo "   (cvr: sort + structures + render, --threads 2, 512x512, best of 3 CLI runs)"
if [ ! -x "$PY" ]; then echo "VTK: not measured: no venv python at $PY"; exit 0; fi
vout=$("$PY" tools/peers/bench_vtk.py "$D" bluntfin:100 post:153 2>/dev/null) || true
[ -n "$vout" ] || vout="VTK: not measured: bench_vtk.py printed nothing"
echo "$vout" | grep '^VTK: not measured' | sed 's/^/   /'
echo "$vout" | grep '^vtk-pt' | while read -r _ name fn vs cells tets win ver; do
  for m in incoherent depthless; do
    best=""
    for i in 1 2 3; do
      s=$("$B/cvr" render --xyz "$D/${name}xyz.bin" --q "$D/${name}q.bin" --function "$fn" --method $m --threads 2 --size 512x512 \
          -o "$B/peers/$name-$m.png" --timings 2>&1 | awk '/^timings:/ {print $3 + $6 + $9}')
      [ -n "$s" ] || continue
      best=$(awk -v a="$best" -v b="$s" 'BEGIN { if (a == "" || b < a) print b; else print a }')
    done
    if [ -z "$best" ]; then echo "   $name $m: cvr render failed"; continue; fi
    awk -v n="$name" -v f="$fn" -v m="$m" -v v="$vs" -v c="$best" -v cells="$cells" -v tets="$tets" -v w="$win" -v ver="$ver" \
      'BEGIN { printf "peer pt %-8s fn %d (%d cells, VTK %d tets): VTK %s PT (%s) %.3f s | cvr %-10s %.4f s | VTK/cvr x%.1f\n", n, f, cells, tets, ver, w, v, m, c, v / c }'
  done
done
echo "== ray casting: VTK vtkUnstructuredGridVolumeRayCastMapper (float Bunyk, median of 3 turns) against cvr's exact oracle"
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
  awk -v n="$name" -v f="$fn" -v v="$vs" -v c="$best" \
    'BEGIN { printf "peer rc %-8s fn %d: VTK UG ray cast %.3f s | cvr oracle (exact, double) %.3f s | VTK/cvr x%.2f\n", n, f, v, c, v / c }'
done
