#!/bin/sh
# Code size per module (text/data/bss of each lib/ object, -O2) and sizeof of every public
# struct, per target (docs/embedded.md). sizeof is read from the symbol sizes of
# arrays `char sizeof_T[sizeof(T)]`, so nothing has to run on the target.
#   embedded/sizes.sh > sizes.md      (targets whose compiler is missing are skipped)
set -eu
SRC=$(cd "$(dirname "$0")/.." && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
STRUCTS=$(cd "$SRC/lib" && sed -n 's/^} \(mdq_[a-z0-9_]*\);.*/\1/p' mdq.h $(sed -n 's/^#include "\(.*\.h\)"$/\1/p' mdq.h))
{
    echo '#include "mdq.h"'
    for s in $STRUCTS; do echo "const char sizeof_$s[sizeof($s)] = {0};"; done
} > "$T/sizes.c"
targets="x86-64:gcc: aarch64:aarch64-linux-gnu-gcc: armhf:arm-linux-gnueabihf-gcc:"
targets="$targets cortex-m7:arm-none-eabi-gcc:cortex-m7 cortex-m4:arm-none-eabi-gcc:cortex-m4"
done_t=""
for t in $targets; do
    name=${t%%:*}; rest=${t#*:}; cc=${rest%%:*}; cpu=${rest#*:}
    command -v "$cc" >/dev/null || { echo "(skipped $name: no $cc)" >&2; continue; }
    cross=${cc%gcc}
    if [ -n "$cpu" ]; then
        make -s -C "$SRC/lib" CROSS="$cross" CPU="$cpu" O="$T/$name" >/dev/null
        fl="-mcpu=$cpu -mthumb $(make -s -C "$SRC/lib" CPU=$cpu -p -n 2>/dev/null | sed -n "s/^FPU_$cpu = //p")"
    else
        make -s -C "$SRC/lib" CC="$cc" AR="${cross}ar" O="$T/$name" >/dev/null
        fl=""
    fi
    $cc -std=c99 -O2 $fl -I"$SRC/lib" -c "$T/sizes.c" -o "$T/$name/sizes.o"
    done_t="$done_t $name"
done
printf '\n### Code size per module (bytes, -O2; data and bss are 0 everywhere: no global state)\n\n'
printf '| module |'; for n in $done_t; do printf ' %s text |' $n; done; printf '\n|---|'
for n in $done_t; do printf -- '---:|'; done; printf '\n'
for m in dq eig handeye refine diagnose pair fs100 status TOTAL; do
    printf '| %s |' "$m"
    for n in $done_t; do
        if [ $m = TOTAL ]; then
            v=$(size "$T/$n"/[!s]*.o "$T/$n/status.o" 2>/dev/null | awk 'NR>1 && $6 !~ /sizes/ {t+=$1; d+=$2; b+=$3} END {print t "/" d "/" b}')
        else
            # a module's files: m.c and m_*.c (refine.c, refine_lm.c, ...)
            v=$(size "$T/$n/$m.o" "$T/$n/$m"_*.o 2>/dev/null | awk 'NR>1 {t+=$1; d+=$2; b+=$3} END {print t "/" d "/" b}')
        fi
        printf ' %s |' "${v%%/*}"
        [ "${v#*/}" = "0/0" ] || printf '(data/bss %s)' "${v#*/}"
    done
    printf '\n'
done
printf '\n### sizeof of the public types (bytes)\n\n| type |'
for n in $done_t; do printf ' %s |' $n; done; printf '\n|---|'
for n in $done_t; do printf -- '---:|'; done; printf '\n'
for s in $STRUCTS; do
    printf '| `%s` |' "$s"
    for n in $done_t; do
        v=$(nm -S "$T/$n/sizes.o" | awk -v k="sizeof_$s" '$4 == k {print $2}')
        printf ' %d |' "0x$v"
    done
    printf '\n'
done
