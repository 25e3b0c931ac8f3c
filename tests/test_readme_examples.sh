#!/bin/sh
# test_readme_examples.sh BIN_DIR - docs/mdq-detect.md's image example, as a user runs it:
# mdq-detect on examples/station_images, scripts/join-csv with the robot CSV, mdq-calibrate;
# X must match the X the images were rendered with (truth.txt) to 0.3 mm / 0.03 degree.
set -eu
BIN=$1
ROOT=$(cd "$(dirname "$0")/.." && pwd)
EX=$ROOT/examples
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$BIN/mdq-detect" --quiet --intrinsics "$EX/camera_1280x720.yaml" --board "$EX/board_6x6.yaml" \
    --csv "$T/cam.csv" "$EX"/station_images/*.jpg
"$ROOT/scripts/join-csv" --by stamp_us "$EX/station_images/robot.csv" "$T/cam.csv" -o "$T/pairs.csv"
"$BIN/mdq-calibrate" --input "$T/pairs.csv" > "$T/x.json"
python3 - "$T/x.json" "$EX/station_images/truth.txt" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))
t = [float(v) for v in open(sys.argv[2]).read().split("\n")[1].split()]
q, p = d["rotation_quaternion"], d["translation_mm"]
dot = abs(sum(a * b for a, b in zip(q, t[:4])))
ang = math.degrees(2 * math.acos(min(1.0, dot)))
dt = math.dist(p, t[4:])
print("samples %d, status %s: X error %.4f mm, %.5f deg (sigma %.4f mm, %.5f deg)"
      % (d["samples"], d["status"], dt, ang, d["sigma_translation_mm"],
         math.degrees(d["sigma_rotation_rad"])))
sys.exit(0 if d["status"] == "ok" and d["samples"] == 12 and dt < 0.3 and ang < 0.03 else 1)
PY
