#!/bin/sh
# Build libmdq (make -C lib) and its lib-only CMocka unit tests with one compiler and run
# them, natively or through an emulator (`make test-cross`).
#   cross_unit.sh SRC OUT CC [RUNNER...]
#   e.g. cross_unit.sh . /tmp/x aarch64-linux-gnu-gcc qemu-aarch64 -L /usr/aarch64-linux-gnu
# Same sources, same tolerances as the x86-64 ctest run; prints one line per test and
# exits non-zero when any fails to build or pass.
set -eu
[ $# -ge 3 ] || { echo "usage: cross_unit.sh SRC OUT CC [RUNNER...]" >&2; exit 2; }
SRC=$(cd "$1" && pwd); OUT=$2; XCC=$3; shift 3
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
make -s -C "$SRC/lib" CC="$XCC" AR="${XAR:-${XCC%gcc}ar}" O="$OUT/lib" >/dev/null
TESTS="test_dq test_eig test_fs100 test_pair test_handeye test_halfturn test_refine test_sigma test_diagnose"
fail=0
for t in $TESTS; do
    if ! $XCC -O2 -g -I"$SRC/lib" -DMDQ_SOURCE_DIR="\"$SRC\"" \
            -DMDQ_JHU_CSV="\"$SRC/examples/jhu_pairs.csv\"" \
            -DMDQ_ETH_DIR="\"$SRC/tests/data/ethz_robot_arm_real\"" \
            "$SRC/tests/$t.c" "$OUT/lib/libmdq.a" -lcmocka -lm -o "$OUT/$t" \
            >"$OUT/$t.build.log" 2>&1; then
        echo "FAIL build $t (see $OUT/$t.build.log)"; fail=1; continue
    fi
    start=$(date +%s)
    if CMOCKA_MESSAGE_OUTPUT=stdout "$@" "$OUT/$t" >"$OUT/$t.log" 2>&1; then
        echo "ok   $t ($(( $(date +%s) - start )) s)"
    else
        echo "FAIL $t (see $OUT/$t.log)"; tail -20 "$OUT/$t.log"; fail=1
    fi
done
exit $fail
