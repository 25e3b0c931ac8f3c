#!/bin/sh
# test_readme_c.sh SOURCE_DIR LIBMDQ_A - the README's library example is real C: extracted from
# README.md, compiled as C99 with every warning an error against lib/'s headers, linked with
# libmdq and called on no stations (it must refuse: too few samples, not crash).
set -eu
SRC=$1 LIB=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
mkdir -p "$T/mdq"
for h in "$SRC"/lib/*.h; do ln -s "$h" "$T/mdq/"; done   # <mdq/mdq.h> as installed
awk '/^```c$/ {on = 1; next} on && /^```$/ {exit} on {print}' "$SRC/README.md" > "$T/example.c"
[ -s "$T/example.c" ] || { echo "FAIL: no \`\`\`c block in README.md"; exit 1; }
cat >> "$T/example.c" <<'C'
#include <stdio.h>
int main(void)
{
    mdq_refine_sample store[1];
    mdq_refine_detail detail[1];
    mdq_he_result closed;
    mdq_refine_result rr;
    mdq_status s = calibrate(NULL, NULL, 0, store, detail, &closed, &rr);
    printf("README example on 0 stations: %s\n", mdq_status_name(s));
    return s == MDQ_OK;
}
C
cc -std=c99 -pedantic -Wall -Wextra -Werror -I"$T" -I"$SRC/lib" "$T/example.c" "$LIB" -lm -o "$T/example"
"$T/example"
echo "README library example: compiles (C99, -Wall -Wextra -Werror), links, refuses 0 stations"
