#!/bin/sh
# ci_fresh.sh — proves README's quick start on a fresh machine (run by .ci/run): in one clean
# clone of HEAD, with the Debian packages and pkg-config hidden behind fakes on PATH until the
# fake apt-get has "installed" them, (1) plain `make` names the missing packages and `make deps`
# instead of failing in the compiler, and installs nothing; (2) `make demo` and (3) `make test`,
# each as the very first command (the clone is cleaned with `git clean -fdx` and the packages
# hidden again between the two), install the packages and then build with the right flags; and
# `make test` installs Debian's python3-numpy and python3-pytest and runs the Python suite too
# (it must not print "python: skipped").
# The fakes: dpkg -s reports the packages absent and pkg-config fails until the marker file
# exists; apt-get install writes the marker. The real packages must already be on the machine
# (.ci/run runs `make deps` first). Usage: tools/ci_fresh.sh [demo|test|all] (default all).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
what=${1:-all}
t=$(mktemp -d "${TMPDIR:-/tmp}/cvr-fresh.XXXXXX")
trap 'rm -rf "$t"' EXIT
real_dpkg=$(command -v dpkg)
real_pc=$(command -v pkg-config)
mkdir "$t/bin"
cat > "$t/bin/dpkg" <<EOF
#!/bin/sh
if [ "\$1" = -s ] && [ ! -e "$t/installed" ]; then
    echo "dpkg-query: package '\$2' is not installed and no information is available" >&2
    exit 1
fi
exec "$real_dpkg" "\$@"
EOF
cat > "$t/bin/apt-get" <<EOF
#!/bin/sh
echo "apt-get \$*" >> "$t/apt.log"
case " \$* " in *" install "*) touch "$t/installed" ;; esac
exit 0
EOF
cat > "$t/bin/pkg-config" <<EOF
#!/bin/sh
[ -e "$t/installed" ] || { echo "sh: 1: pkg-config: not found" >&2; exit 127; }
exec "$real_pc" "\$@"
EOF
chmod +x "$t/bin/dpkg" "$t/bin/apt-get" "$t/bin/pkg-config"
export PATH="$t/bin:$PATH"
# a user's clone: no NASA data beside it unless CVR_DATA says so
unset CVR_DATA MAKEFLAGS MAKELEVEL MFLAGS || true

fresh() { # a clean clone (made once, cleaned after), packages "absent" again
    rm -f "$t/installed" "$t/apt.log"
    if [ -d "$t/c1" ]; then (cd "$t/c1" && git clean -fdxq); else git clone -q "$root" "$t/c1"; fi
}
fail() { echo "ci_fresh: FAIL: $*" >&2; exit 1; }

if [ "$what" = all ] || [ "$what" = demo ]; then
    fresh
    echo "ci_fresh: plain make without the packages"
    if (cd "$t/c1" && make) > "$t/make.log" 2>&1; then fail "plain make succeeded without the packages"; fi
    grep -q "libopenexr-dev" "$t/make.log" || { cat "$t/make.log"; fail "plain make did not name libopenexr-dev"; }
    grep -q "make deps" "$t/make.log" || { cat "$t/make.log"; fail "plain make did not point to make deps"; }
    if grep -q "error:" "$t/make.log"; then cat "$t/make.log"; fail "plain make reached the compiler"; fi
    [ ! -e "$t/apt.log" ] || fail "plain make installed packages"
    sed 's/^/  | /' "$t/make.log"
    echo "ci_fresh: make demo as the first command"
    (cd "$t/c1" && make demo) > "$t/demo.log" 2>&1 || { tail -40 "$t/demo.log"; fail "make demo"; }
    grep -q "apt-get install" "$t/apt.log" || fail "make demo did not install the packages"
    grep -q "libopenexr-dev" "$t/apt.log" || fail "make demo did not install libopenexr-dev"
    grep -q "libmicrohttpd-dev" "$t/apt.log" || fail "make demo did not install libmicrohttpd-dev (the CLI's)"
    ls "$t/c1/out/"*.png >/dev/null 2>&1 || fail "make demo wrote no PNG"
    grep "^demo:" "$t/demo.log" | sed 's/^/  | /'
fi
if [ "$what" = all ] || [ "$what" = test ]; then
    fresh
    echo "ci_fresh: make test as the first command"
    (cd "$t/c1" && make test) > "$t/test.log" 2>&1 || { tail -60 "$t/test.log"; fail "make test"; }
    grep -q "apt-get install" "$t/apt.log" || fail "make test did not install the packages"
    grep -q "libexpat1-dev" "$t/apt.log" || fail "make test did not install libexpat1-dev"
    grep -q "python3-numpy" "$t/apt.log" || fail "make test did not install python3-numpy"
    grep -q "python3-pytest" "$t/apt.log" || fail "make test did not install python3-pytest"
    if grep -q "python: skipped" "$t/test.log"; then grep "python:" "$t/test.log"; fail "make test skipped the Python suite"; fi
    grep -q "^python: .*pytest" "$t/test.log" || fail "make test did not run the Python suite"
    grep -E "^run_tests: |passed in|make test: " "$t/test.log" | sed 's/^/  | /'
fi
echo "ci_fresh: ok"
