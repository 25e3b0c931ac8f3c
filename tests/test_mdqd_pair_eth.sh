#!/bin/sh
# One pairing engine, live and offline (lib/pair.c), on the real ETH streams:
#  - an LCM log of the hand stream (fs100_pose_t) and the camera stream as target_pose_t only
#    (camera pose inverted to T_cam_target, mm) replayed through mdqd in interpolate mode with
#    --clock-offset auto: the offset is estimated from target_pose_t (no image is left as
#    no_clock), within 5 ms of the -12..-20 ms of angular-speed correlation;
#  - mdq-calibrate --robot/--camera --invert-cam on the CSVs, with its own offset, gives an X
#    within 0.05 deg / 0.5 mm of mdqd's (mdqd holds the images that arrive before its offset
#    locks and pairs them once it has: none is no_clock, both use the same images; before,
#    mdqd dropped 149 and was 0.094 deg / 1.9 mm off), and with mdqd's offset within
#    0.01 deg / 0.1 mm (the same engine; mdqd's published estimate converges to the full
#    refinement).
#   usage: test_mdqd_pair_eth.sh MAKE_POSE_LOG MDQD MDQ_CALIBRATE SRC_DIR
MPL=$1 MDQD=$2 CAL=$3 SRC=$4
D="$SRC/tests/data/ethz_robot_arm_real"
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
# robot rows with 12 decimals, every second image (15 Hz: keeps the test well under a minute),
# unit quaternions, and cam_inv.csv: those images inverted to T_cam_target (for target_pose_t)
python3 "$SRC/tests/eth_csv.py" "$D" "$W" --robot-q fixed --camera-q unit --camera-every 2 \
    --inverted-camera || exit 1
"$MPL" "$W/robot.csv" "$W/cam_inv.csv" ir 1 "$W/eth.lcmlog" || exit 1
"$MDQD" --lcm-url "file://$W/eth.lcmlog" --camera ir:1:eye-in-hand --pairing interpolate \
    --clock-offset auto --result "$W/mdqd.json" 2> "$W/mdqd.err"
echo "mdqd exit $?"; cat "$W/mdqd.err"
"$CAL" --setup eye-in-hand --invert-cam --robot "$W/robot.csv" --camera "$W/cam.csv" \
    > "$W/offline.json" 2> "$W/cal.err" || { cat "$W/cal.err"; echo "FAIL: mdq-calibrate"; exit 1; }
cat "$W/cal.err"
python3 - "$W/mdqd.json" "$W/offline.json" "$W/mdqd.err" <<'PY'
import json, math, sys
m = json.load(open(sys.argv[1])); o = json.load(open(sys.argv[2]))
m = m[0] if isinstance(m, list) else m
bad = []
off = m.get("clock_offset_us")
print(f"mdqd: {m.get('samples')} samples, offset {off}, status {m.get('status')}, t {m.get('translation_mm')}")
print(f"offline: {o['samples']} samples, offset {o['clock_offset_us']}, t {o['translation_mm']}")
if not m.get("translation_mm"): sys.exit("FAIL: mdqd gave no estimate")
if off is None or not (-25000 <= off <= -7000): bad.append(f"mdqd offset {off}")
qa, qb = m["rotation_quaternion"], o["rotation_quaternion"]
ang = 2 * math.degrees(math.acos(min(1.0, abs(sum(a * b for a, b in zip(qa, qb))))))
dt = math.dist(m["translation_mm"], o["translation_mm"])
print(f"mdqd vs offline: {ang:.4f} deg, {dt:.3f} mm")
if not (ang <= 0.05 and dt <= 0.5): bad.append("not within 0.05 deg / 0.5 mm")
ncam = o["camera_rows"]
import re
err = open(sys.argv[3]).read()
nc = re.search(r"no_clock (\d+)", err)
nc = int(nc.group(1)) if nc else 0
print(f"mdqd no_clock: {nc} of {ncam} images")
if nc > 0: bad.append(f"no_clock {nc} of {ncam}")
if m.get("samples") != o["samples"]: bad.append(f"mdqd {m.get('samples')} samples, offline {o['samples']}")
if bad: sys.exit("FAIL: " + "; ".join(bad))
PY
rc=$?
# the same engine on the same data: the camera rows mdqd used (any it dropped as no_clock
# would be the first ones) with mdqd's offset -> within 0.01 deg / 0.1 mm of mdqd's X
NC=$(sed -n 's/.*no_clock \([0-9]*\).*/\1/p' "$W/mdqd.err" | head -1); NC=${NC:-0}
OFF=$(python3 -c "import json,sys; m=json.load(open(sys.argv[1])); m=m[0] if isinstance(m,list) else m; print(m['clock_offset_us'])" "$W/mdqd.json")
{ head -1 "$W/cam.csv"; tail -n +$((NC + 2)) "$W/cam.csv"; } > "$W/cam_same.csv"
"$CAL" --setup eye-in-hand --invert-cam --robot "$W/robot.csv" --camera "$W/cam_same.csv" \
    --clock-offset "$OFF" > "$W/same.json" 2> /dev/null || { echo "FAIL: mdq-calibrate (same rows)"; rc=1; }
python3 - "$W/mdqd.json" "$W/same.json" <<'PY' || rc=1
import json, math, sys
m = json.load(open(sys.argv[1])); o = json.load(open(sys.argv[2]))
m = m[0] if isinstance(m, list) else m
qa, qb = m["rotation_quaternion"], o["rotation_quaternion"]
ang = 2 * math.degrees(math.acos(min(1.0, abs(sum(a * b for a, b in zip(qa, qb))))))
dt = math.dist(m["translation_mm"], o["translation_mm"])
print(f"mdqd vs offline on the same {o['samples']} images and offset: {ang:.4f} deg, {dt:.3f} mm")
sys.exit(0 if ang <= 0.01 and dt <= 0.1 else "FAIL: not within 0.01 deg / 0.1 mm")
PY
[ $rc -eq 0 ] && echo "test_mdqd_pair_eth: ok"
exit $rc
