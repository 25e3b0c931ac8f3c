#!/bin/sh
# The core builds under the strictest flags we promise (docs/embedded.md):
#   1. -std=c99 -pedantic -Werror -Wall -Wextra -Wconversion -Wshadow -Wvla, gcc and clang;
#   2. -ffreestanding (gcc and clang): then every symbol libmdq needs from outside is a C99
#      <math.h> function or one of the memcpy/memmove/memset/memcmp that freestanding GCC and
#      Clang require of the environment - no stdio, no heap, no other libc.
# usage: pedantic_build.sh [SRC_DIR]
set -eu
SRC=$(cd "${1:-$(dirname "$0")/..}" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
STRICT="-std=c99 -pedantic -Werror -Wall -Wextra -Wconversion -Wshadow -Wvla"
LIBM="acos asin atan atan2 ceil copysign cos cosh exp expm1 fabs floor fmax fmin fmod hypot
llround lround log log10 log1p nan pow round sin sincos sinh sqrt tan tanh trunc cbrt"
ALLOWED=" $(echo $LIBM) memcpy memmove memset memcmp "
fail=0
for cc in gcc clang; do
    command -v $cc >/dev/null || { echo "FAIL: $cc not installed"; fail=1; continue; }
    for mode in strict freestanding; do
        flags="$STRICT -O2"
        [ $mode = freestanding ] && flags="$STRICT -O1 -ffreestanding"   # -O1: time only
        d="$T/$cc-$mode"; mkdir -p "$d"
        ok=1
        for f in "$SRC"/lib/*.c; do
            if ! $cc $flags -c "$f" -o "$d/$(basename "$f" .c).o" 2>"$d/err"; then
                echo "FAIL: $cc $mode: $(basename "$f")"; head -5 "$d/err"; ok=0
            fi
        done
        if [ $ok = 1 ] && [ $mode = freestanding ]; then
            defined=" $(nm --defined-only "$d"/*.o | awk 'NF == 3 {print $3}' | tr '\n' ' ') "
            for s in $(nm -u "$d"/*.o | awk '{print $NF}' | grep -v ':$' | sort -u); do
                case "$defined" in *" $s "*) continue ;; esac
                case "$ALLOWED" in *" $s "*) continue ;; esac
                echo "FAIL: $cc freestanding: libmdq needs $s (not libm, not mem*)"; ok=0
            done
        fi
        [ $ok = 1 ] && echo "ok: $cc $mode ($flags)" || fail=1
    done
done
exit $fail
