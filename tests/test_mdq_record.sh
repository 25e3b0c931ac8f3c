#!/bin/sh
# Record now, calibrate later: fs100_pose_t in an LCM log -> mdq-emit --csv ->
# a robot CSV with the same poses (within the message's 1 um / 0.0001 deg-per-angle
# quantisation: <= 2 um, <= 0.0005 deg),
# which mdq-calibrate --robot/--camera calibrates like the original.
#   usage: test_mdq_record.sh MAKE_POSE_LOG MDQ_EMIT MDQ_CALIBRATE SRC_DIR
MPL=$1 EMIT=$2 CAL=$3 SRC=$4
D="$SRC/tests/data/ethz_robot_arm_real"
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
fail=0; bad() { echo "FAIL: $*"; fail=1; }
python3 "$SRC/tests/eth_csv.py" "$D" "$W" --normalise || exit 1
"$MPL" "$W/robot.csv" "$W/cam.csv" ir 1 "$W/log.lcmlog" 2>/dev/null || exit 1
"$EMIT" "$W/log.lcmlog" --csv "$W/rec.csv" 2> "$W/err" || bad "mdq-emit --csv: $(cat "$W/err")"
cat "$W/err"
python3 - "$W/robot.csv" "$W/rec.csv" <<'PY' || fail=1
import csv, math, sys
a = list(csv.DictReader(open(sys.argv[1]))); b = list(csv.DictReader(open(sys.argv[2])))
if len(a) != len(b): sys.exit(f"FAIL: {len(a)} poses recorded as {len(b)} rows")
dt = dr = 0
for r, s in zip(a, b):
    if r["stamp_us"] != s["stamp_us"] or s["group"] != "1" or s["tool"] != "0":
        sys.exit(f"FAIL: row {r} -> {s}")
    dt = max(dt, math.dist([float(r[k]) for k in ("robot_x", "robot_y", "robot_z")],
                           [float(s[k]) for k in ("robot_x", "robot_y", "robot_z")]))
    c = abs(sum(float(r[k]) * float(s[k]) for k in ("robot_qw", "robot_qx", "robot_qy", "robot_qz")))
    dr = max(dr, 2 * math.degrees(math.acos(min(1.0, c))))
print(f"round trip: {len(b)} poses, max {dt * 1000:.2f} um, {dr:.6f} deg")
if not (dt <= 0.002 and dr <= 5e-4): sys.exit("FAIL: not the same poses")
PY
# record now, calibrate later: the recorded CSV calibrates like the original
"$CAL" --setup eye-in-hand --invert-cam --robot "$W/robot.csv" --camera "$W/cam.csv" --clock-offset -12000 > "$W/a.json" 2>/dev/null || bad "calibrate original"
"$CAL" --setup eye-in-hand --invert-cam --robot "$W/rec.csv" --camera "$W/cam.csv" --clock-offset -12000 > "$W/b.json" 2>/dev/null || bad "calibrate recorded"
python3 - "$W/a.json" "$W/b.json" <<'PY' || fail=1
import json, math, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
d = math.dist(a["translation_mm"], b["translation_mm"])
print(f"original vs recorded robot CSV: X differs by {d:.4f} mm")
sys.exit(0 if d <= 0.01 else 1)
PY
# a log without fs100_pose_t: exit 1
"$EMIT" "$W/log.lcmlog" --csv "$W/none.csv" --group 2 2>/dev/null && bad "--group 2 (none) exited 0"
[ $fail -eq 0 ] && echo "test_mdq_record: ok"
exit $fail
