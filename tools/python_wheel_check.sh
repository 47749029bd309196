#!/bin/sh
# python_wheel_check.sh — the Python package's install paths as a user takes them (issue 29; the
# .ci/run step python-wheel). Nothing here uses CVR_LIBRARY, CVR_BUILD or PYTHONPATH (they are
# unset first); the packages come from PyPI into fresh venvs.
#   W1  a clean clone of the repository this script sits in (its last commit), a fresh venv,
#       `pip install ./python` exactly as docs/python.md says (no make before it): import cvr from
#       a folder outside the clone; README's Python examples, cut out of README.md verbatim, run
#       there; the clone deleted, cvr imported and a render made again.
#   W2  python/tests against the installed package (CVR_TEST_INSTALLED=1), with the PyPI-only
#       peers installed: pyvista, matplotlib, pillow, mypy (mypy --strict on the examples and on
#       python/tests/typing_user.py, a user's script over the whole public API).
#   W3  `python -m build python/`: an sdist holding the C sources (csrc/) and, built from that
#       sdist, a py3-none-PLATFORM wheel holding cvr/libcvr.so; `auditwheel show`, `auditwheel
#       repair`; the repaired wheel in a fresh venv, imported and rendering with the system's
#       copies of the libraries libcvr links hidden (all but those a manylinux policy lets a
#       wheel take from the system, libz and libexpat among them, and those Python loads):
#       inside `unshare -rm` each is covered by a bind mount of /dev/null, and the process's
#       /proc/self/maps must show them loaded from the wheel's cvr.libs/.
# PYTHON picks the interpreter for the venvs (default python3: a CPython 3.8+ with venv). PyPI
# downloads are cached in build/pip-cache of the repository (PIP_CACHE_DIR).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
root=$(git -C "$here" rev-parse --show-toplevel)
py=${PYTHON:-python3}
unset CVR_LIBRARY CVR_BUILD CVR_CLI PYTHONPATH CVR_TEST_INSTALLED
work=$(mktemp -d "${TMPDIR:-/tmp}/cvr-wheel.XXXXXX")
trap 'rm -rf "$work"' EXIT
mkdir -p "$root/build/pip-cache"
export PIP_CACHE_DIR="$root/build/pip-cache" PIP_DISABLE_PIP_VERSION_CHECK=1 PYTHONDONTWRITEBYTECODE=1
t0=$(date +%s)
say() { echo "python-wheel [$(( $(date +%s) - t0 )) s]: $*"; }
data=${CVR_DATA:-$root/../shared/data}

# ---- W1 ----
say "W1: git clone $root; python3 -m venv; pip install ./python"
git clone -q "$root" "$work/clone"
"$py" -m venv "$work/venv"
v="$work/venv/bin"
(cd "$work/clone" && "$v/pip" install -q ./python)
# outside the clone, laid out as a user's project: test_golden.py finds its golden in ../../data/examples
mkdir -p "$work/outside/python/examples" "$work/outside/data/examples"
cd "$work/outside/python/examples"
"$v/python" -c 'import cvr, os; p = cvr.library_path(); print("import cvr:", cvr.__version__, p)
assert p.startswith(os.path.dirname(cvr.__file__)), p'
# README's Python blocks, verbatim, as files named by their first comment line
"$v/python" - "$work/clone/README.md" <<'EOF'
import re, sys
text = open(sys.argv[1], encoding="utf-8").read()
blocks = re.findall(r"```python\n(.*?)```", text, re.S)
names = [re.match(r"# (\S+\.py) ", b).group(1) for b in blocks]
assert {"bluntfin.py", "test_golden.py"} <= set(names), names
for n, b in zip(names, blocks):
    open(n, "w", encoding="utf-8").write(b)
print("README examples:", ", ".join(names))
EOF
"$v/pip" install -q pytest
if [ -f "$data/bluntfinxyz.bin" ]; then
    CVR_DATA=$data "$v/python" bluntfin.py
else
    say "bluntfin.py skipped: no NASA data in $data (set CVR_DATA)"
fi
# test_golden.py outside the clone: the first run writes its golden, the second passes
"$v/python" -m pytest -q -p no:cacheprovider test_golden.py | tail -1
"$v/python" -m pytest -q -p no:cacheprovider test_golden.py | tail -1 | grep -q "1 passed"
say "W1: the clone deleted; import cvr again"
mv "$work/clone" "$work/gone" && rm -rf "$work/gone"
"$v/python" -c 'import cvr; r = cvr.render(cvr.Grid.synthetic("warped:5x5x5"), camera=cvr.Camera(size=(32, 32)))
assert r.rgb.shape == (32, 32, 3) and r.rgba.shape == (32, 32, 4); print("after the clone was deleted:", r)'

# ---- W2 ----
say "W2: python/tests against the installed package (pyvista, matplotlib, pillow, mypy from PyPI)"
git clone -q "$root" "$work/clone"
"$v/pip" install -q pyvista matplotlib pillow mypy
# the suite's output to a file: through a pipe to tail, its exit status would be tail's
rc=0
(cd "$work/clone" && CVR_TEST_INSTALLED=1 MPLBACKEND=Agg "$v/python" -m pytest -q -p no:cacheprovider \
    --basetemp="$work/pytest" python/tests) >"$work/w2.log" 2>&1 || rc=$?
if [ "$rc" != 0 ]; then cat "$work/w2.log"; echo "W2: python/tests failed (exit $rc)"; exit 1; fi
tail -1 "$work/w2.log"
say "W2: mypy --strict python/examples and python/tests/typing_user.py (a script over the whole public API)"
(cd "$work/clone/python/examples" && "$v/mypy" --strict --no-incremental --cache-dir=/dev/null bluntfin.py test_golden.py \
    ../tests/typing_user.py)

# ---- W3 ----
say "W3: python -m build python/; auditwheel show / repair"
"$v/pip" install -q build auditwheel patchelf
"$v/python" -m build -q --outdir "$work/dist" "$work/clone/python" >"$work/build.log" 2>&1 || { tail -40 "$work/build.log"; exit 1; }
sdist=$(ls "$work/dist"/cvr-*.tar.gz)
wheel=$(ls "$work/dist"/cvr-*.whl)
echo "sdist: $(basename "$sdist"), wheel: $(basename "$wheel")"
tar tzf "$sdist" > "$work/sdist.list"  # listed to files: grep -q on a pipe cuts the lister short
grep '/csrc/src/grid/grid.c$' "$work/sdist.list" >/dev/null || { echo "the sdist holds no C sources"; exit 1; }
case "$(basename "$wheel")" in *-py3-none-linux_*.whl) ;; *) echo "not a py3-none-PLATFORM wheel"; exit 1 ;; esac
"$v/python" -m zipfile -l "$wheel" > "$work/wheel.list"
grep 'cvr/libcvr.so' "$work/wheel.list" >/dev/null || { echo "the wheel holds no cvr/libcvr.so"; exit 1; }
# setup.py B6: ParaView's presets file and its licence notice, in the sdist and in the wheel
grep '/csrc/tests/data/PARAVIEW-LICENSE.txt$' "$work/sdist.list" >/dev/null || { echo "the sdist holds no ParaView licence"; exit 1; }
for f in cvr/data/paraview-ColorMaps.json cvr/data/PARAVIEW-LICENSE.txt; do
    grep "$f" "$work/wheel.list" >/dev/null || { echo "the wheel holds no $f"; exit 1; }
done
"$v/auditwheel" show "$wheel"
PATH="$v:$PATH" "$v/auditwheel" repair -w "$work/wheelhouse" "$wheel" >"$work/repair.log" 2>&1 || { cat "$work/repair.log"; exit 1; }
fixed=$(ls "$work/wheelhouse"/cvr-*.whl)
echo "repaired: $(basename "$fixed")"
"$py" -m venv "$work/venv2"
"$work/venv2/bin/pip" install -q "$fixed"
# the system copies to hide: what the unrepaired library links, less what Python itself maps
mkdir "$work/unzipped" && (cd "$work/unzipped" && "$v/python" -m zipfile -e "$wheel" .)
ldd "$work/unzipped/cvr/libcvr.so" | awk '$2 == "=>" && $3 ~ /^\// { print $1, $3 }' > "$work/linked"
"$work/venv2/bin/python" -c 'import numpy, zlib; print(open("/proc/self/maps").read())' > "$work/pymaps"
# the libraries a manylinux policy lets a wheel take from the system (libc, libm, libz, libexpat, ...)
policy=$(basename "$fixed" | sed -n 's/.*-\(manylinux_[0-9]*_[0-9]*\)_[a-z0-9_]*\.whl$/\1/p')
"$v/python" - "$policy" > "$work/allowed" <<'EOF'
import json, os, sys
import auditwheel.policy as p
for pol in json.load(open(os.path.join(os.path.dirname(p.__file__), "manylinux-policy.json"))):
    if pol["name"] == sys.argv[1]:
        print("\n".join(pol["lib_whitelist"]))
EOF
[ -s "$work/allowed" ] || { echo "no manylinux policy for $(basename "$fixed")"; exit 1; }
hide=""
while read -r name path; do
    if grep -qx "$name" "$work/allowed"; then echo "not hidden (the $policy policy's system library): $name"; continue; fi
    real=$(readlink -f "$path")
    if grep -q "$real\$" "$work/pymaps"; then echo "not hidden (Python itself loads it): $real"; continue; fi
    hide="$hide $real"
done < "$work/linked"
echo "hidden:$hide"
cat > "$work/check.py" <<'EOF'
import sys, cvr
r = cvr.render(cvr.Grid.synthetic("warped:5x5x5"), "tetra", camera=cvr.Camera(size=(24, 24)),
               tf="paraview:Cool to Warm")  # the presets file the wheel carries (setup.py B6)
assert r.rgb.shape == (24, 24, 3)
maps = open("/proc/self/maps").read()
for real in sys.argv[1:]:
    assert real not in maps, "the system copy was loaded: " + real
libs = sorted({l.split()[-1] for l in maps.splitlines() if "cvr.libs/" in l or l.endswith("cvr/libcvr.so")})
print("repaired wheel: renders; libraries from the wheel:", ", ".join(p.rsplit("/", 1)[1] for p in libs))
EOF
mounts=""
for f in $hide; do mounts="$mounts mount --bind /dev/null $f &&"; done
cd "$work"
if unshare -rm sh -c "true" 2>/dev/null; then
    unshare -rm sh -c "$mounts $work/venv2/bin/python $work/check.py $hide"
else
    say "unshare -rm is not allowed here: the system copies stay; checking /proc/self/maps only"
    "$work/venv2/bin/python" "$work/check.py" $hide
fi
say "passed"
