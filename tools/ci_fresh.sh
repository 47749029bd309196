#!/bin/sh
# ci_fresh.sh — proves README's quick start on a fresh machine (run by .ci/run): in clean clones
# of HEAD, with the Debian packages and pkg-config hidden behind fakes on PATH until the fake
# apt-get has "installed" them, (1) plain `make` names the missing packages and `make deps`
# instead of failing in the compiler, and installs nothing; (2) `make demo` and (3) `make test`,
# each as the very first command, install the packages and then build with the right flags.
# The fakes: dpkg -s reports the packages absent and pkg-config fails until the marker file
# exists; apt-get install writes the marker. The real packages must already be on the machine
# (.ci/run runs `make deps` first). Usage: tools/ci_fresh.sh [demo|test|all] (default all).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
what=${1:-all}
t=$(mktemp -d /tmp/cvr-fresh.XXXXXX)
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

fresh() { # fresh NAME: a clean clone, packages "absent" again
    rm -rf "$t/$1" "$t/installed" "$t/apt.log"
    git clone -q "$root" "$t/$1"
}
fail() { echo "ci_fresh: FAIL: $*" >&2; exit 1; }

if [ "$what" = all ] || [ "$what" = demo ]; then
    fresh c1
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
    ls "$t/c1/out/"*.png >/dev/null 2>&1 || fail "make demo wrote no PNG"
    grep "^demo:" "$t/demo.log" | sed 's/^/  | /'
fi
if [ "$what" = all ] || [ "$what" = test ]; then
    fresh c2
    echo "ci_fresh: make test as the first command"
    (cd "$t/c2" && make test) > "$t/test.log" 2>&1 || { tail -60 "$t/test.log"; fail "make test"; }
    grep -q "apt-get install" "$t/apt.log" || fail "make test did not install the packages"
    grep -q "libexpat1-dev" "$t/apt.log" || fail "make test did not install libexpat1-dev"
    tail -1 "$t/test.log" | sed 's/^/  | /'
fi
echo "ci_fresh: ok"
