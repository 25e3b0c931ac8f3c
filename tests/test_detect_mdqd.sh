#!/bin/sh
# End to end through the daemon: rendered images of known robot stations and a
# known X (test_detect_gen: eye-to-hand, camera fixed, board on the flange) -> mdq-detect
# (tag_detections_t into an LCM log) -> a log with the robot's fs100_pose_t at 100 Hz, still
# at each station around its images (make_station_log) -> mdqd (settle pairing) -> X within
# 0.3 mm / 0.03 deg of the generator's truth, status ok, one sample per station.
# With GRID_BOARD set (an examples/ file, e.g. board_checkerboard.yaml, board_charuco.yaml)
# the same with that board's points (board.h POINT GRIDS) instead of AprilTags.
# usage: test_detect_mdqd.sh MDQ_DETECT TEST_DETECT_GEN MAKE_STATION_LOG MDQD SRC_DIR WORK_DIR
set -eu
DET=$1 GEN=$2 MSL=$3 MDQD=$4 SRC=$5 W=$6
N=10      # stations
IMAGES=5  # images per station (mdqd's default settle_images)
CAM=ca_e2h
. "$SRC/tests/render_stations.sh"
[ -z "${GRID_BOARD:-}" ] || B=$SRC/examples/$GRID_BOARD # after render_stations.sh set its own

render_stations 7
[ "$(ls "$W/img" | wc -l)" -eq $((N * IMAGES)) ] || { echo "FAIL: staged images"; exit 1; }
detect_stations
merge_stations "$W/merged.lcmlog"
mdqd_yaml "$W/mdqd.yaml"
"$MDQD" --lcm-url "file://$W/merged.lcmlog" --config "$W/mdqd.yaml" --result "$W/result.json"

python3 - "$W/result.json" "$W/gen/truth.txt" $CAM $N <<'PY'
import json, math, sys
res = json.load(open(sys.argv[1]))
t = [float(v) for v in open(sys.argv[2]).read().split()]
cam, n = sys.argv[3], int(sys.argv[4])
r = [r for r in res if r["camera"] == cam and r["group"] == 1]
if len(r) != 1:
    sys.exit("FAIL: no single result for %s: %s" % (cam, res))
r = r[0]
q, p = r["rotation_quaternion"], r["translation_mm"]
ang = 2 * math.degrees(math.acos(min(1.0, abs(sum(a * b for a, b in zip(q, t[:4]))))))
dt = math.dist(p, t[4:])
print("mdqd end to end: status %s, %d samples (%d stations), X error %.4f mm, %.5f deg"
      % (r["status"], r["samples"], n, dt, ang))
bad = []
if r["status"] != "ok": bad.append("status %s" % r["status"])
if r["samples"] != n: bad.append("samples %d != %d stations" % (r["samples"], n))
if not (dt <= 0.3 and ang <= 0.03): bad.append("X not within 0.3 mm / 0.03 deg")
if bad: sys.exit("FAIL: " + "; ".join(bad))
PY
echo "test_detect_mdqd${GRID_BOARD:+ ($GRID_BOARD)}: ok"
