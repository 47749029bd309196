#!/bin/sh
# demo.sh BUILD — what `make demo` does after building (grows with the project).
set -eu
B=${1:-build}
"$B/cvr" --version
