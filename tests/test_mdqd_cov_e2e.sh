#!/bin/sh
# mdqd weighted by the board poses' covariances, end to end: rendered stations at
# mixed distances (test_detect_gen, 0.45-1.6 m) -> mdq-detect (LCM log: tag_detections_t,
# target_pose_t + target_pose_cov_t; and its CSV with cov_00..cov_55) -> a log with the
# robot's fs100_pose_t (make_station_log) -> mdqd, settle pairing, twice:
#   targets:    target_pose_t + target_pose_cov_t (mdq-detect's own poses and covariances):
#               X must equal offline `mdq-calibrate --method refined` on mdq-detect's CSV
#               (one row per station, the same poses and cov_*) to 1e-4 mm / 1e-6 rad, and
#               be weighted with every sample's covariance;
#   detections: tag_detections_t (mdqd's own board pose and covariance, corner_model edge,
#               the default: board.h EDGE BIAS as mdq-detect's): weighted, X within 0.05 of
#               its sigmas of the offline fit (the poses differ a little: mdqd fits the
#               distorted corners, mdq-detect the undistorted ones; mdqd measures the cells on
#               the refined corners, mdq-detect on AprilTag's).
# corner_model radial (corner_bias_px 0.01) is still weighted and within 4 sigma of the truth.
# Then --no-pose-covariance gives the unweighted fit (weighted false), and the journal of
# the targets run replays to the same X (JSON equal).
# usage: test_mdqd_cov_e2e.sh MDQ_DETECT TEST_DETECT_GEN MAKE_STATION_LOG MDQD MDQ_CALIBRATE
#                             MDQ_EMIT SRC_DIR WORK_DIR
set -eu
DET=$1 GEN=$2 MSL=$3 MDQD=$4 CAL=$5 EMIT=$6 SRC=$7 W=$8
N=14      # stations
IMAGES=3  # images per station (copies of one rendering: the station's mean is that pose)
CAM=ca_e2h
. "$SRC/tests/render_stations.sh"

render_stations 21 0.45 1.6
detect_stations --csv "$W/det.csv"
merge_stations "$W/det_merged.lcmlog"
merge_stations "$W/tgt_merged.lcmlog" targets
# board.h EDGE BIAS, as mdq-detect's own covariances (the default; radial: corner_bias_px)
mdqd_yaml "$W/mdqd.yaml" "corner_model: edge"
"$MDQD" --lcm-url "file://$W/tgt_merged.lcmlog" --config "$W/mdqd.yaml" --quiet \
    --journal "$W/journal" --result "$W/tgt.json"
"$MDQD" --lcm-url "file://$W/det_merged.lcmlog" --config "$W/mdqd.yaml" --quiet \
    --result "$W/det.json"
"$MDQD" --lcm-url "file://$W/tgt_merged.lcmlog" --config "$W/mdqd.yaml" --quiet \
    --no-pose-covariance --result "$W/tgt_unweighted.json"
# the radial model (corner_bias_px, the model before corner_model): still weighted and right
sed 's/^corner_model: edge$/corner_model: radial\ncorner_bias_px: 0.01/' "$W/mdqd.yaml" \
    > "$W/mdqd_radial.yaml"
"$MDQD" --lcm-url "file://$W/det_merged.lcmlog" --config "$W/mdqd_radial.yaml" --quiet \
    --result "$W/det_radial.json"
# the journal alone (no input messages: an empty log) gives the same result
: > "$W/empty.lcmlog"
"$MDQD" --lcm-url "file://$W/empty.lcmlog" --config "$W/mdqd.yaml" --quiet \
    --journal "$W/journal" --result "$W/replay.json"

# offline: mdq-detect's CSV, the first image of each station (its K copies are one pose)
# with the robot pose at its time as mdqd received it (mdq-emit --csv of the log: FS100
# units, um and 1e-4 deg, not the generator's full precision)
"$EMIT" "$W/tgt_merged.lcmlog" --csv "$W/robot_rx.csv" > /dev/null 2>&1
python3 - "$W/robot_rx.csv" "$W/det.csv" $IMAGES "$W/pairs.csv" <<'PY'
import csv, sys
robot = {int(r["stamp_us"]): r for r in csv.DictReader(open(sys.argv[1]))}
det = sorted(csv.DictReader(open(sys.argv[2])), key=lambda r: int(r["stamp_us"]))
k = int(sys.argv[3])
assert len(det) % k == 0, "mdq-detect: %d poses, not %d per station" % (len(det), k)
cols = ["robot_x", "robot_y", "robot_z", "robot_qw", "robot_qx", "robot_qy", "robot_qz"]
cam = [c for c in det[0].keys() if c.startswith("cam_") or c.startswith("cov_")]
with open(sys.argv[4], "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(cols + cam)
    for i in range(len(det) // k):
        d = det[k * i]
        r = robot[int(d["stamp_us"])]
        assert all(d[c] != "" for c in cam), "station %d: a pose without covariance" % i
        w.writerow([r[c] for c in cols] + [d[c] for c in cam])
PY
"$CAL" --method refined --input "$W/pairs.csv" > "$W/offline.json"

python3 - "$W" "$W/gen/truth.txt" $N <<'PY'
import json, math, sys
W, n = sys.argv[1], int(sys.argv[3])
t = [float(v) for v in open(sys.argv[2]).read().split()]
def one(p):
    r = json.load(open(p))
    return r[0] if isinstance(r, list) else r
tgt, det, unw, rep, off, rad = (one("%s/%s.json" % (W, k)) for k in
                                ("tgt", "det", "tgt_unweighted", "replay", "offline",
                                 "det_radial"))
def diff(a, b):
    qa, qb = a["rotation_quaternion"], b["rotation_quaternion"]
    dot = min(1.0, abs(sum(x * y for x, y in zip(qa, qb))))
    return 2 * math.acos(dot), math.dist(a["translation_mm"], b["translation_mm"])
truth = {"rotation_quaternion": t[:4], "translation_mm": t[4:]}
bad = []
for name, r in (("targets", tgt), ("detections", det), ("offline", off), ("unweighted", unw),
                ("radial", rad)):
    er, et = diff(r, truth)
    print("%-10s status %-4s weighted %-5s samples %2d with cov %2s cov_scale %-6s "
          "X error %.4f mm %.5f deg (sigma %.4f mm %.5f deg)"
          % (name, r["status"], r["weighted"], r["samples"], r["samples_with_covariance"],
             "%.3g" % r["covariance_scale"] if r["covariance_scale"] is not None else "-",
             et, math.degrees(er), r["sigma_translation_mm"],
             math.degrees(r["sigma_rotation_rad"])))
    if r["status"] != "ok": bad.append("%s: status %s: %s" % (name, r["status"], r["message"]))
    if r["samples"] != n: bad.append("%s: %d samples, not %d" % (name, r["samples"], n))
    if et > 4 * r["sigma_translation_mm"] or er > 4 * r["sigma_rotation_rad"]:
        bad.append("%s: X not within 4 sigma of the truth" % name)
for name, r in (("targets", tgt), ("detections", det), ("offline", off), ("radial", rad)):
    if not (r["weighted"] is True and r["samples_with_covariance"] == n):
        bad.append("%s: not weighted by %d covariances" % (name, n))
if unw["weighted"] is not False: bad.append("--no-pose-covariance: weighted")
dr, dt = diff(tgt, off)
print("targets vs offline: %.2e mm %.2e rad; sigma %.4f vs %.4f mm"
      % (dt, dr, tgt["sigma_translation_mm"], off["sigma_translation_mm"]))
if dt > 1e-4 or dr > 1e-6: bad.append("targets != offline (%.2e mm, %.2e rad)" % (dt, dr))
if abs(tgt["sigma_translation_mm"] / off["sigma_translation_mm"] - 1) > 1e-3:
    bad.append("targets sigma != offline sigma")
dr, dt = diff(det, off)
print("detections vs offline: %.2e mm %.2e rad (%.2f / %.2f of the sigmas)"
      % (dt, dr, dt / off["sigma_translation_mm"], dr / off["sigma_rotation_rad"]))
if dt > 0.05 * off["sigma_translation_mm"] or dr > 0.05 * off["sigma_rotation_rad"]:
    bad.append("detections not within 0.05 sigma of offline")
dr, dt = diff(rad, off)
print("radial (corner_bias_px 0.01) vs offline: %.4f mm %.2e rad (%.2f / %.2f of the sigmas)"
      % (dt, dr, dt / off["sigma_translation_mm"], dr / off["sigma_rotation_rad"]))
dr, dt = diff(unw, tgt)
print("unweighted vs weighted: %.4f mm %.2e rad" % (dt, dr))
if rep["dual_quaternion"] != tgt["dual_quaternion"] or rep["weighted"] is not True:
    bad.append("journal replay: %s vs %s" % (rep["dual_quaternion"], tgt["dual_quaternion"]))
if bad: sys.exit("FAIL: " + "; ".join(bad))
PY
echo "test_mdqd_cov_e2e: ok"
