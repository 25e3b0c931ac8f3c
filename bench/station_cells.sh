#!/bin/sh
# station_cells.sh BUILD [FIRST LAST [N]] - error bars of X on the README's kind of stations:
# for each seed FIRST..LAST (default 1..24) build/bin/test_detect_gen renders N (default 12)
# stations of a known X (eye-to-hand, board_6x6, camera_1280x720), mdq-detect finds the tags
# and corners, scripts/join-csv pairs them with the robot poses, and mdq-calibrate fits X by
# --method reprojection (reported sigmas: drivers/vision/reproj.h "Error bars"; also its
# independent-corner rule, sigma_*_iid) and by the default weighted refined. Prints err/sigma
# per cell and the RMS over the cells. About 15 s per cell on 2 cores. Not part of `make
# bench`; docs/benchmarks.md "Reprojection refinement" quotes a run.
set -eu
B=${1:?usage: station_cells.sh BUILD [FIRST LAST [N]]}
FIRST=${2:-1}; LAST=${3:-24}; N=${4:-12}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
EX=$ROOT/examples
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
s=$FIRST
while [ "$s" -le "$LAST" ]; do
    rm -rf "$W/c" && mkdir -p "$W/c"
    "$B/bin/test_detect_gen" "$EX/board_6x6.yaml" "$EX/camera_1280x720.yaml" "$W/c" "$N" "$s" > /dev/null
    "$B/bin/mdq-detect" --quiet --intrinsics "$EX/camera_1280x720.yaml" --board "$EX/board_6x6.yaml" \
        --csv "$W/c/cam.csv" --corners "$W/c/corners.csv" "$W"/c/*.png
    "$ROOT/scripts/join-csv" --by stamp_us "$W/c/robot.csv" "$W/c/cam.csv" -o "$W/c/pairs.csv"
    "$B/bin/mdq-calibrate" --method reprojection --input "$W/c/pairs.csv" --corners "$W/c/corners.csv" \
        --intrinsics "$EX/camera_1280x720.yaml" --board "$EX/board_6x6.yaml" > "$W/c/rp.json" 2> /dev/null
    "$B/bin/mdq-calibrate" --input "$W/c/pairs.csv" > "$W/c/rf.json" 2> /dev/null
    python3 - "$W/c" "$s" >> "$W/rows" <<'PY'
import json, math, sys
d = sys.argv[1]
t = [l for l in open(d + '/truth.txt') if not l.startswith('#')][0].split()
qt, tt = list(map(float, t[:4])), list(map(float, t[4:7]))
def err(r):
    dot = abs(sum(a * b for a, b in zip(r['dual_quaternion'][:4], qt)))
    return 2 * math.acos(min(1.0, dot)), math.dist(r['translation_mm'], tt)
rp, rf = json.load(open(d + '/rp.json')), json.load(open(d + '/rf.json'))
a, b = err(rp)
c, e = err(rf)
x = rp['reprojection']
print(sys.argv[2], a / rp['sigma_rotation_rad'], b / rp['sigma_translation_mm'],
      a / x['sigma_rotation_rad_iid'], b / x['sigma_translation_mm_iid'],
      c / rf['sigma_rotation_rad'], e / rf['sigma_translation_mm'])
PY
    s=$((s + 1))
done
python3 - "$W/rows" <<'PY'
import math, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[1])]
print('seed | reprojection err/sigma rot, trans | its iid rule | weighted refined')
for r in rows:
    print('%4d | %.2f, %.2f | %.2f, %.2f | %.2f, %.2f' % tuple(r))
rms = lambda k: math.sqrt(sum(r[k] ** 2 for r in rows) / len(rows))
print('RMS over %d cells | %.2f, %.2f | %.2f, %.2f | %.2f, %.2f' %
      (len(rows), rms(1), rms(2), rms(3), rms(4), rms(5), rms(6)))
PY
