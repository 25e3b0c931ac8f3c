#!/bin/sh
# test_scale_4dof_cli.sh - the camera scale on four-axis data through mdq-calibrate and the
# stored scale in a verification against it (judge_scale.h, calfile.h):
#  - SCARA-like stations (scripts/gen-four-axis, 20, both setups, --fix-axis at the truth) of
#    a board printed at 98.5 % and at 100 %: --scale check weak naming the scale at 98.5 %, ok
#    at 100 % (no false warning); --scale estimate ok, camera_scale within 3 of its sigma of
#    the print, X within 4 sigma of the truth (before: estimate gave "degenerate" and no X);
#  - stations with 5 mm of x/y travel and no z travel: s not observable: estimate weak saying
#    so with camera_scale null and X at s = 1, check ok with camera_scale null and a note;
#  - --reference: a 98.5 % print calibrated with --scale estimate verifies another set of
#    the same cell as consistent; the same calibration without its scale (scale_mode fixed,
#    camera_scale null: what the reader did before) flags it (exit 3).
#   usage: test_scale_4dof_cli.sh MDQ_CALIBRATE SRC_DIR
CAL=$1 SRC=$2
GEN="$SRC/scripts/gen-four-axis"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok   $1"; }
bad() { echo "FAIL $1"; fails=$((fails + 1)); }

# json NAME FILE PYTHON-EXPR: over r = the result, t = $T/truth.json
json() {
    if python3 - "$2" "$T/truth.json" "$3" <<'PY'
import json, math, sys
r = json.load(open(sys.argv[1])); t = json.load(open(sys.argv[2]))
ok = eval(sys.argv[3])
if not ok:
    print("  status %s: %s; camera_scale %s +- %s" % (r.get("status"), r.get("message"),
          r.get("camera_scale"), r.get("camera_scale_sigma")))
sys.exit(0 if ok else 1)
PY
    then ok "$1"; else bad "$1"; fi
}

yfix() { python3 -c "import json; print(json.load(open('$T/truth.json'))['y_axis_component_mm'])"; }

for setup in eye-to-hand eye-in-hand; do
    for ps in 0.985 1.0; do
        "$GEN" --setup "$setup" --print-scale "$ps" --truth "$T/truth.json" > "$T/d.csv"
        Y=$(yfix)
        for m in check estimate; do
            "$CAL" --setup "$setup" --fix-axis "Y=$Y" --scale $m --input "$T/d.csv" \
                > "$T/$m.json" 2> "$T/$m.err"
            echo "$?" > "$T/$m.rc"
        done
        if [ "$ps" = 0.985 ]; then
            json "$setup $ps: check weak, camera larger by 1.5 %" "$T/check.json" \
                'r["status"] == "weak" and "1.5 %" in r["message"] and "larger than the robot" in r["message"]'
        else
            json "$setup $ps: check ok (no false warning)" "$T/check.json" \
                'r["status"] == "ok" and r["camera_scale"] is not None'
        fi
        json "$setup $ps: estimate ok, camera_scale within 3 sigma of the print" "$T/estimate.json" \
            "r['status'] == 'ok' and r['scale_mode'] == 'estimate' and abs(r['camera_scale'] - $ps) < 3 * r['camera_scale_sigma'] and r['camera_scale_sigma'] < 1e-3"
        json "$setup $ps: estimate's X within 4 sigma of the truth" "$T/estimate.json" \
            'math.dist(r["translation_mm"], t["X_translation_mm"]) < 4 * r["sigma_translation_mm"]'
    done
done

# s not observable: 5 mm of x/y travel, no z travel
"$GEN" --xy-mm 5 --z-mm 0 --print-scale 0.985 --truth "$T/truth.json" > "$T/d.csv"
Y=$(yfix)
for m in check estimate fixed; do
    "$CAL" --fix-axis "Y=$Y" --scale $m --input "$T/d.csv" > "$T/$m.json" 2> "$T/$m.err"
done
json "no travel: estimate weak, not observable, no number" "$T/estimate.json" \
    'r["status"] == "weak" and "not observable" in r["message"] and "unobservable length" in r["message"] and r["camera_scale"] is None'
json "no travel: estimate's X is the s = 1 solve" "$T/estimate.json" \
    "r['translation_mm'] == json.load(open('$T/fixed.json'))['translation_mm']"
json "no travel: check gives no number" "$T/check.json" 'r["camera_scale"] is None'
if grep -q "camera scale is not observable" "$T/check.err"; then ok "no travel: check's note says so"
else bad "no travel: check's note says so"; cat "$T/check.err"; fi

# --reference: the stored scale applied to the new camera poses
"$GEN" --print-scale 0.985 --seed 1 --truth "$T/truth.json" > "$T/r1.csv"
"$GEN" --print-scale 0.985 --seed 2 > "$T/r2.csv"
Y=$(yfix)
"$CAL" --fix-axis "Y=$Y" --scale estimate --input "$T/r1.csv" > "$T/cal.json" 2>/dev/null
python3 - "$T/cal.json" "$T/cal_noscale.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["scale_mode"], d["camera_scale"] = "fixed", None
json.dump(d, open(sys.argv[2], "w"))
PY
"$CAL" --fix-axis "Y=$Y" --scale fixed --reference "$T/cal.json" --input "$T/r2.csv" \
    > "$T/v.json" 2>/dev/null; rc=$?
[ "$rc" = 0 ] && ok "reference with its scale: exit 0" || bad "reference with its scale: exit $rc"
json "reference with its scale: consistent" "$T/v.json" \
    'r["verification"]["consistent"] is True and r["verification"]["translation_mm"] < 2'
"$CAL" --fix-axis "Y=$Y" --scale fixed --reference "$T/cal_noscale.json" --input "$T/r2.csv" \
    > "$T/v0.json" 2>/dev/null; rc=$?
[ "$rc" = 3 ] && ok "reference without its scale: exit 3" || bad "reference without its scale: exit $rc"
json "reference without its scale: flagged" "$T/v0.json" \
    'r["verification"]["consistent"] is False and r["verification"]["translation_mm"] > 10'

[ "$fails" = 0 ] && echo "all passed" && exit 0
echo "$fails failed"; exit 1
