#!/bin/sh
# demo.sh BUILD — what `make demo` runs after building: renders the blunt fin (density) with
# the default transfer function to out/bluntfin.png, or a built-in synthetic grid when the NASA
# files are absent, and says which grid it used and where it wrote the image.
set -eu
B=${1:-build}
DATA=${CVR_DATA:-../shared/data}
mkdir -p out
if [ -r "$DATA/bluntfinxyz.bin" ] && [ -r "$DATA/bluntfinq.bin" ]; then
    echo "demo: grid = NASA blunt fin ($DATA/bluntfinxyz.bin, bluntfinq.bin), density"
    "$B/cvr" info --xyz "$DATA/bluntfinxyz.bin" --q "$DATA/bluntfinq.bin"
    "$B/cvr" render --xyz "$DATA/bluntfinxyz.bin" --q "$DATA/bluntfinq.bin" --function 100 \
        --method incoherent --size 512x512 --azimuth 210 --elevation 30 --unit-distance 0.4 \
        --timings -o out/bluntfin.png
    echo "demo: wrote out/bluntfin.png"
else
    echo "demo: NASA files not found in $DATA (set CVR_DATA; see README) — using synthetic grid ogrid:33x65x17"
    "$B/cvr" info --grid ogrid:33x65x17
    "$B/cvr" render --grid ogrid:33x65x17 --method incoherent --size 512x512 --elevation 35 --timings -o out/ogrid.png
    echo "demo: wrote out/ogrid.png"
fi
