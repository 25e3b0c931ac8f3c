#!/bin/sh
# man_usage.sh PROGRAM ARGS... - PROGRAM's output (its --help, for help2man) with the usage
# block in the form help2man takes for SYNOPSIS: "Usage: prog ...", continuation lines
# ("   [--more]") joined, further forms as "   or: prog ...". Keeps PROGRAM's exit status.
prog=$1
shift
out=$("$prog" "$@") || exit $?
printf '%s\n' "$out" | awk -v prog="$(basename "$prog")" '
NR == 1 && /^usage:/ { sub(/^usage:/, "Usage:"); u = $0; inu = 1; next }
inu && /^ +\[/ { sub(/^ +/, " "); u = u $0; next }
inu && $1 == prog { print u; sub(/^ +/, ""); u = "   or: " $0; next }
inu { print u; inu = 0 }
{ print }
END { if (inu) print u }'
