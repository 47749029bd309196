#!/bin/sh
# check_deps.sh [cmocka] — run before every compile (the Makefile's deps-ready): are the
# packages the build needs present? Says which Debian packages are missing and how to get them
# (`make deps`), and fails, instead of letting the compiler fail on a missing header.
# pkg-config answers for the libraries; without a working pkg-config every one counts as missing.
# the library: libpng, OpenEXR, expat (VTK XML), zlib (its compressed blocks), cJSON (ParaView
# colour-map presets), liblz4 and liblzma (VTK's LZ4 and LZMA compressed blocks); the tests also
# need cmocka; the command-line tool alone links libmicrohttpd (`cvr explore`'s server)
mods="libpng:libpng-dev OpenEXR:libopenexr-dev expat:libexpat1-dev zlib:zlib1g-dev libcjson:libcjson-dev liblz4:liblz4-dev liblzma:liblzma-dev libmicrohttpd:libmicrohttpd-dev"
[ "${1:-}" = cmocka ] && mods="$mods cmocka:libcmocka-dev"
missing=""
if ! pkg-config --version >/dev/null 2>&1; then
    missing="pkg-config"
    for m in $mods; do missing="$missing ${m#*:}"; done
else
    for m in $mods; do
        pkg-config --exists "${m%%:*}" 2>/dev/null || missing="$missing ${m#*:}"
    done
fi
[ -z "$missing" ] && exit 0
missing=$(echo $missing)
echo "cvr: the build needs packages that are missing: $missing" >&2
echo "cvr: run 'make deps' to install them (Debian: apt-get, with sudo when not root)," >&2
echo "cvr: or 'make demo' / 'make test', which install them first." >&2
exit 1
