#!/bin/sh
# The stack check can fail: a public function whose 5000-byte array sits in an
# out-of-line static callee must be reported over a 4096-byte budget (the callee's frame is
# summed into the caller's worst case), and recursion must be refused.
set -eu
D=$(cd "$1" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
cat > t.c <<'C'
__attribute__((noinline)) static int big(int i) { volatile char b[5000]; b[i] = 1; return b[0]; }
int pub(int i) { return big(i) + 1; }
int small(int i) { return i + 1; }
C
cat > r.c <<'C'
int rec(int i) { return i > 0 ? rec(i - 1) * 3 + 1 : 0; }
C
printf '* 4096\n' > budget.txt
gcc -O2 -fstack-usage -fcallgraph-info=su -c t.c
if python3 "$D/stack_usage.py" . --budget budget.txt > out.txt; then
    echo "FAIL: 5 KB through a callee passed a 4 KB budget"; cat out.txt; exit 1
fi
grep -q '^pub .*OVER BUDGET' out.txt || { echo "FAIL: pub not flagged"; cat out.txt; exit 1; }
grep '^small ' out.txt | grep -q 'OVER' && { echo "FAIL: small flagged"; exit 1; }
rm -f t.ci t.su t.o
gcc -O0 -fstack-usage -fcallgraph-info=su -c r.c
if python3 "$D/stack_usage.py" . --budget budget.txt > out.txt 2>&1; then
    echo "FAIL: recursion accepted"; cat out.txt; exit 1
fi
grep -q recursion out.txt || { echo "FAIL: no recursion message"; cat out.txt; exit 1; }
echo "ok: over-budget and recursion detected"
