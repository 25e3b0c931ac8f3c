#!/bin/sh
# Stack budget of libmdq's public functions (docs/embedded.md): builds lib/ with
# gcc -O2 -fstack-usage -fcallgraph-info=su and sums each public function's deepest call
# path (tests/stack_usage.py); fails when one exceeds its line in tests/stack_budget.txt.
# usage: stack_budget.sh [SRC_DIR] [--table | --header lib/mdq.h | --annotate lib/mdq.h]
# (STACK_BUDGET=file overrides the budget file; STACK_CC the compiler, default gcc;
# STACK_CFLAGS extra flags, e.g. -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard)
set -eu
SRC=$(cd "${1:-$(dirname "$0")/..}" && pwd)
[ $# -gt 0 ] && shift
CC=${STACK_CC:-gcc}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
for f in "$SRC"/lib/*.c; do
    b=$(basename "$f" .c)
    (cd "$T" && $CC -std=c99 -O2 ${STACK_CFLAGS:-} -fstack-usage -fcallgraph-info=su -c "$f" -o "$b.o")
done
BUDGET=${STACK_BUDGET:-$SRC/tests/stack_budget.txt}
python3 "$SRC/tests/stack_usage.py" "$T" --budget "$BUDGET" "$@"
