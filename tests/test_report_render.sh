#!/bin/sh
# test_report_render.sh - render mdq-calibrate --report with headless Chromium (issue 12.5)
# and check a non-trivial PNG comes out (the picture itself is looked at by a person:
# MDQ_REPORT_PNG=path keeps it). Skips (77) when Debian's chromium is not installed.
# usage: test_report_render.sh MDQ-CALIBRATE SRCDIR
set -u
CAL=$1 SRC=$2
BROWSER=$(command -v chromium || command -v chromium-browser || true)
[ -n "$BROWSER" ] || { echo "SKIP: no chromium (apt-get install chromium)"; exit 77; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$CAL" --units m --input "$SRC/examples/jhu_pairs.csv" --report "$T/report.html" \
    > /dev/null 2>&1 || { echo "FAIL: mdq-calibrate --report"; exit 1; }
# no network: the page has nothing to fetch, and the browser is told not to try
HOME=$T timeout 120 "$BROWSER" --headless --no-sandbox --disable-gpu \
    --disable-background-networking --no-first-run --hide-scrollbars \
    --window-size=1024,2400 --screenshot="$T/report.png" "file://$T/report.html" \
    > "$T/chromium.log" 2>&1
size=$(wc -c < "$T/report.png" 2>/dev/null || echo 0)
if [ "$size" -lt 20000 ]; then
    echo "FAIL: no screenshot ($size bytes)"; tail -5 "$T/chromium.log"; exit 1
fi
# a PNG of the requested size
python3 - "$T/report.png" <<'PY' || exit 1
import struct, sys
b = open(sys.argv[1], "rb").read(32)
w, h = struct.unpack(">II", b[16:24])
ok = b[:8] == b"\x89PNG\r\n\x1a\n" and w >= 1000 and h >= 2000
print(("PASS" if ok else "FAIL") + f": rendered {w}x{h} PNG")
sys.exit(0 if ok else 1)
PY
[ -n "${MDQ_REPORT_PNG:-}" ] && cp "$T/report.png" "$MDQ_REPORT_PNG"
echo "PASS: report rendered ($size bytes)"
