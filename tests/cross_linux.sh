#!/bin/sh
# `make test-cross` for one Linux target: lib/ and its CMocka unit tests built
# with the Debian cross compiler and run under qemu-user (tests/cross_unit.sh).
#   cross_linux.sh aarch64|armhf OUT_DIR
set -eu
[ $# -eq 2 ] || { echo "usage: cross_linux.sh aarch64|armhf OUT_DIR" >&2; exit 2; }
SRC=$(cd "$(dirname "$0")/.." && pwd)
case $1 in
aarch64) T=aarch64-linux-gnu; Q=qemu-aarch64 ;;
armhf)   T=arm-linux-gnueabihf; Q=qemu-arm ;;
*) echo "cross_linux.sh: unknown target $1" >&2; exit 2 ;;
esac
for tool in $T-gcc $Q; do
    command -v $tool >/dev/null || { echo "cross_linux.sh: $tool missing (scripts/install-cross-deps $1)"; exit 1; }
done
start=$(date +%s)
echo "== $1: $T-gcc, $Q"
"$SRC/tests/cross_unit.sh" "$SRC" "$2" $T-gcc $Q -L /usr/$T -E LD_LIBRARY_PATH=/usr/lib/$T
echo "== $1: all passed in $(( $(date +%s) - start )) s"
