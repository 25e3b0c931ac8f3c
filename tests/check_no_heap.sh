#!/bin/sh
# check_no_heap.sh ARCHIVE            fail if ARCHIVE references malloc/calloc/realloc/free
# check_no_heap.sh --build SRC OUT    first build SRC/Makefile alone into OUT with cc
set -eu
if [ "$1" = "--build" ]; then
    rm -rf "$3" && mkdir -p "$3"
    make -s -C "$2" O="$3" CC=cc >/dev/null
    lib="$3/libmdq.a"
else
    lib="$1"
fi
[ -f "$lib" ] || { echo "FAIL: no $lib"; exit 1; }
heap=$(nm -u "$lib" | awk '{print $NF}' | grep -xE 'malloc|calloc|realloc|free|aligned_alloc|posix_memalign' || true)
if [ -n "$heap" ]; then
    echo "FAIL: $lib uses the heap: $heap"
    exit 1
fi
other=$(nm -u "$lib" | awk '{print $NF}' | sort -u | tr '\n' ' ')
echo "ok: $lib references no heap function (undefined symbols: $other)"
