#!/bin/sh
# mdqd --method reprojection end to end: rendered images of known stations and a
# known X (test_detect_gen) -> mdq-detect (tag_detections_t into an LCM log) -> a log with
# the robot's fs100_pose_t (make_station_log, settle) -> mdqd --method reprojection:
#   - X within 4 of its sigmas of the truth, status ok, method "reprojection", every
#     station in the fit; the last calibration_t published carries the fit's X and sigmas;
#   - the same X as offline mdq-calibrate --method reprojection on the same images
#     (mdq-detect --csv --corners, pairs with the image column, the robot poses mdqd used)
#     within 0.02 of its sigmas;
#   - a restart from the journal (sample_t + sample_corners_t) gives the same result, bit
#     for bit, twice; a journal without its corners records (an older mdqd) loads and is
#     refined, with "method_note" saying why;
#   - a camera with target_pose_t input only (no intrinsics / board): warned at start,
#     "method": "refined" with "method_note", status ok;
#   - bad --method / config method: usage errors.
# usage: test_reproj_mdqd.sh MDQ_DETECT TEST_DETECT_GEN MAKE_STATION_LOG MAKE_POSE_LOG MDQD
#        MDQ_CALIBRATE MDQ_EMIT SRC_DIR WORK_DIR
set -eu
DET=$1 GEN=$2 MSL=$3 MPL=$4 MDQD=$5 CAL=$6 EMIT=$7 SRC=$8 W=$9
N=12      # stations
IMAGES=2  # images per station (settle: their corners averaged)
CAM=ca_e2h
. "$SRC/tests/render_stations.sh"

render_stations 11
cd "$W"
detect_stations
merge_stations merged.lcmlog
mdqd_yaml mdqd.yaml "method: reprojection"
"$MDQD" --lcm-url "file://$W/merged.lcmlog" --config mdqd.yaml --journal J --no-fsync \
    --publish-url "file://$W/pub.lcmlog?mode=w" --result live.json 2> live.err
cat live.err
"$EMIT" --json pub.lcmlog > pub.json
# offline on the same images (one per station), with the robot poses mdqd used (its journal's
# sample_t: the FS100 integers, 1 um and 1e-4 deg, of make_station_log's log)
"$DET" --intrinsics "$K" --board "$B" --quiet --csv cam.csv --corners corners.csv gen
python3 "$SRC/scripts/join-csv" gen/robot.csv cam.csv --by image -o pairs0.csv
python3 - J/mdqd-journal.lcmlog pairs0.csv pairs.csv <<'PY'
import csv, struct, sys
b, robot, i = open(sys.argv[1], "rb").read(), [], 0
while i < len(b):
    num, ts, cl, dl = struct.unpack(">QQII", b[i + 4:i + 28])
    if b[i + 28:i + 28 + cl] == b"MDQ_SAMPLE":
        m, o = b[i + 28 + cl:i + 28 + cl + dl], 24        # fingerprint, utime, image_utime
        o += 4 + struct.unpack(">i", m[o:o + 4])[0] + 2   # camera, group
        o += 4 + struct.unpack(">i", m[o:o + 4])[0]       # setup
        robot.append(struct.unpack(">8d", m[o:o + 64]))
    i += 28 + cl + dl
def mul(a, b):
    return (a[0]*b[0]-a[1]*b[1]-a[2]*b[2]-a[3]*b[3], a[0]*b[1]+a[1]*b[0]+a[2]*b[3]-a[3]*b[2],
            a[0]*b[2]-a[1]*b[3]+a[2]*b[0]+a[3]*b[1], a[0]*b[3]+a[1]*b[2]-a[2]*b[1]+a[3]*b[0])
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == len(robot), (len(rows), len(robot))
for row, q in zip(rows, robot):
    P, D = q[:4], q[4:]
    t = mul(D, (P[0], -P[1], -P[2], -P[3]))                # t = 2 D conj(P)
    for k, v in zip(("robot_qw", "robot_qx", "robot_qy", "robot_qz"), P): row[k] = "%.17g" % v
    for k, v in zip(("robot_x", "robot_y", "robot_z"), t[1:]): row[k] = "%.17g" % (2 * v)
w = csv.DictWriter(open(sys.argv[3], "w", newline=""), fieldnames=list(rows[0].keys()),
                   lineterminator="\n")
w.writeheader()
w.writerows(rows)
PY
"$CAL" --method reprojection --input pairs.csv --intrinsics "$K" --board "$B" \
    --corners corners.csv > offline.json 2> offline.err
: > empty.lcmlog
"$MDQD" --lcm-url "file://$W/empty.lcmlog" --config mdqd.yaml --journal J --no-fsync \
    --result restart1.json --quiet
"$MDQD" --lcm-url "file://$W/empty.lcmlog" --config mdqd.yaml --journal J --no-fsync \
    --result restart2.json --quiet
# an older journal: the same samples without their corners records
python3 - J/mdqd-journal.lcmlog old.lcmlog <<'PY'
import struct, sys
b, out, i, kept = open(sys.argv[1], "rb").read(), bytearray(), 0, 0
while i < len(b):
    num, ts, cl, dl = struct.unpack(">QQII", b[i + 4:i + 28])
    n = 28 + cl + dl
    if b[i + 28:i + 28 + cl] != b"MDQ_SAMPLE_CORNERS":
        out += b[i:i + n]
        kept += 1
    i += n
open(sys.argv[2], "wb").write(out)
print("older journal: %d of the records kept" % kept)
PY
mkdir -p OLD && cp old.lcmlog OLD/mdqd-journal.lcmlog
"$MDQD" --lcm-url "file://$W/empty.lcmlog" --config mdqd.yaml --journal OLD --no-fsync \
    --result old.json --quiet

python3 - live.json offline.json restart1.json restart2.json old.json gen/truth.txt $CAM $N \
    pub.json <<'PY'
import json, math, sys
live, off, r1, r2, old = [json.load(open(p)) for p in sys.argv[1:6]]
t = [float(v) for v in open(sys.argv[6]).read().split()]
cam, n = sys.argv[7], int(sys.argv[8])
pub = [c for c in json.load(open(sys.argv[9]))["calibrations"] if c["camera"] == cam]
TOL = 0.02
def one(res):
    r = [r for r in res if r["camera"] == cam and r["group"] == 1]
    if len(r) != 1: sys.exit("FAIL: no single result for %s" % cam)
    return r[0]
live, r1, r2, old = one(live), one(r1), one(r2), one(old)
def diff(r, q2, p2):
    q, p = r["rotation_quaternion"], r["translation_mm"]
    return (2 * math.acos(min(1.0, abs(sum(a * b for a, b in zip(q, q2))))), math.dist(p, p2))
er, et = diff(live, t[:4], t[4:])
dr, dt = diff(live, off["rotation_quaternion"], off["translation_mm"])
sr, st = live["sigma_rotation_rad"], live["sigma_translation_mm"]
rp = live["reprojection"]
print("mdqd --method reprojection: status %s, %d samples, X err %.2e rad (sigma %.2e) %.4f mm "
      "(sigma %.4f); vs offline %.3f / %.3f sigma; %d corners, %.4f px RMS"
      % (live["status"], live["samples"], er, sr, et, st, dr / sr, dt / st,
         rp["corners_used"], rp["rms_px"]))
bad = []
if live["status"] != "ok" or live["method"] != "reprojection": bad.append("status/method")
if live["samples"] != n: bad.append("samples %d != %d" % (live["samples"], n))
if not (er < 4 * sr and et < 4 * st): bad.append("X not within 4 sigma of the truth")
if not (dr < TOL * sr and dt < TOL * st): bad.append("X not within %g sigma of offline" % TOL)
if rp["corners"] < 130 * n or rp["stations_in_fit"] != n or len(rp["stations"]) != n:
    bad.append("corners/stations %d/%d" % (rp["corners"], rp["stations_in_fit"]))
if "utime" not in rp["stations"][0]: bad.append("stations not labelled by utime")
if off["reprojection"]["corners"] != rp["corners"]: bad.append("offline corners differ")
# calibration_t: the fit's X and sigmas (not the refined X it started from)
near = lambda a, b, tol: all(abs(x - y) <= tol * max(1.0, abs(y)) for x, y in zip(a, b))
if len(pub) != 1 or not near(pub[0]["dual_quaternion"], live["dual_quaternion"], 1e-9) or \
   not near([pub[0]["sigma_rotation_rad"], pub[0]["sigma_translation_mm"]], [sr, st], 1e-6) or \
   near(pub[0]["dual_quaternion"], rp["refined_dual_quaternion"], 1e-9):
    bad.append("calibration_t is not the fit's")
for name, r in (("restart", r1), ("second restart", r2)):
    for key in ("status", "method", "dual_quaternion", "sigma_rotation_rad",
                "sigma_translation_mm", "reprojection"):
        if r.get(key) != live.get(key): bad.append("%s: %s differs" % (name, key))
print("older journal: method %s, status %s, note: %s"
      % (old["method"], old["status"], old.get("method_note")))
if old["method"] != "refined" or old["status"] != "ok" or "reprojection" in old or \
   "have tag corners" not in old.get("method_note", ""):
    bad.append("older journal")
if bad: sys.exit("FAIL: " + "; ".join(bad))
PY
grep -q "reprojection fit over $N stations" live.err || { echo "FAIL: summary line"; exit 1; }

# target_pose_t only: warned, refined
python3 - pairs.csv robot_t.csv cam_t.csv <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
R = ["robot_x", "robot_y", "robot_z", "robot_qw", "robot_qx", "robot_qy", "robot_qz"]
C = ["cam_x", "cam_y", "cam_z", "cam_qw", "cam_qx", "cam_qy", "cam_qz"]
with open(sys.argv[2], "w") as r, open(sys.argv[3], "w") as c:
    r.write("stamp_us," + ",".join(R) + "\n")
    c.write("stamp_us," + ",".join(C) + "\n")
    for i, row in enumerate(rows):
        s = 2000000 + 1000000 * i
        for dt in (-20000, 0, 20000):
            r.write("%d,%s\n" % (s + dt, ",".join(row[k] for k in R)))
        c.write("%d,%s\n" % (s, ",".join(row[k] for k in C)))
PY
"$MPL" robot_t.csv cam_t.csv ca_t 1 target.lcmlog
rc=0
"$MDQD" --lcm-url "file://$W/target.lcmlog" --camera ca_t:1:eye-to-hand --method reprojection \
    --pairing interpolate --clock-offset 0 --result target.json 2> target.err || rc=$?
cat target.err
[ $rc -eq 0 ] || { echo "FAIL: target_pose_t only: exit $rc"; exit 1; }
grep -q "warning: camera ca_t group 1: method reprojection needs tag_detections_t" target.err ||
    { echo "FAIL: no warning for target_pose_t only"; exit 1; }
python3 - target.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))[0]
print("target_pose_t only: method %s, status %s, %d samples, note: %s"
      % (r["method"], r["status"], r["samples"], r.get("method_note")))
ok = r["method"] == "refined" and r["status"] == "ok" and "reprojection" not in r and \
     "no intrinsics and board" in r.get("method_note", "")
sys.exit(0 if ok else "FAIL: target_pose_t only result")
PY

# usage
"$MDQD" --help | head -1 | grep -q "^usage: mdqd" || { echo "FAIL: --help"; exit 1; }
"$MDQD" --help | grep -q -- "--method refined|reprojection" || { echo "FAIL: --help --method"; exit 1; }
rc=0; "$MDQD" --method ml --camera a:1:eye-to-hand 2> err.txt || rc=$?
[ $rc -eq 2 ] && grep -q "method must be refined or reprojection" err.txt ||
    { echo "FAIL: bad --method: exit $rc"; cat err.txt; exit 1; }
sed 's/^method: reprojection/method: corners/' mdqd.yaml > bad.yaml
rc=0; "$MDQD" --config bad.yaml --lcm-url "file://$W/empty.lcmlog" 2> err.txt || rc=$?
[ $rc -eq 2 ] && grep -q "method must be refined or reprojection" err.txt ||
    { echo "FAIL: bad config method: exit $rc"; cat err.txt; exit 1; }
echo "test_reproj_mdqd: ok"
