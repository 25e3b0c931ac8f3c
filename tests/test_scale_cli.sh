#!/bin/sh
# test_scale_cli.sh - mdq-calibrate --scale check|estimate|fixed end to end (judge_scale.h):
# the shipped jhu pairs (a 0.64 % camera scale), the same with the camera translations
# scaled as a 98.5 % print would (x 1/0.985), and a refused value.
# usage: test_scale_cli.sh MDQ-CALIBRATE SOURCE_DIR
set -u
CAL=$1 SRC=$2
JHU=$SRC/examples/jhu_pairs.csv
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
failures=0 passes=0
check() { # NAME PYTHON-EXPR (d_check, d_est, d_fixed: the documents)
    if python3 - "$T" "$2" <<'PY'
import json, sys, os
t = sys.argv[1]
d = {m: json.load(open(os.path.join(t, m + ".json"))) for m in ("check", "estimate", "fixed")}
sys.exit(0 if eval(sys.argv[2], {"d": d, "abs": abs}) else 1)
PY
    then echo "ok   $1"; passes=$((passes + 1))
    else echo "FAIL $1"; failures=$((failures + 1)); fi
}
run3() { # INPUT
    for m in check estimate fixed; do
        "$CAL" --units m --scale $m --input "$1" > "$T/$m.json" 2>/dev/null ||
            { echo "FAIL --scale $m: exit $?"; failures=$((failures + 1)); }
    done
}

run3 "$JHU"
check "jhu check: weak naming the scale and X's move" \
    'd["check"]["status"] == "weak" and "0.64 % +- 0.2 % smaller" in d["check"]["message"] and "X moves by 4.4 mm" in d["check"]["message"]'
check "jhu check: X is the fixed solve's" 'd["check"]["translation_mm"] == d["fixed"]["translation_mm"]'
check "jhu fixed: ok, no scale" 'd["fixed"]["status"] == "ok" and d["fixed"]["camera_scale"] is None and d["fixed"]["scale_mode"] == "fixed"'
check "jhu estimate: ok with the scale it used" \
    'd["estimate"]["status"] == "ok" and d["estimate"]["scale_mode"] == "estimate" and abs(d["estimate"]["camera_scale"] - d["check"]["camera_scale"]) < 1e-12'
check "jhu estimate: sigma includes the scale's uncertainty" \
    'd["estimate"]["sigma_translation_mm"] > d["fixed"]["sigma_translation_mm"]'
check "jhu estimate: X moved by scale_shift_mm" \
    'abs(sum((a - b) ** 2 for a, b in zip(d["estimate"]["translation_mm"], d["fixed"]["translation_mm"])) ** 0.5 - d["estimate"]["scale_shift_mm"]) < 1e-6'
check "jhu estimate: no held-out error per sample where none was computed" \
    'd["estimate"]["holdout_stations"] > 0 or all(s["holdout_translation_mm"] is None and s["holdout_rotation_deg"] is None and s["holdout_predicted_mm"] is None for s in d["estimate"]["samples_detail"])'

# a 98.5 % print: every camera translation 1/0.985 too large
awk -F, 'BEGIN { OFS = "," } /^#/ { print; next }
    !h { for (i = 1; i <= NF; i++) if ($i ~ /^cam_[xyz]$/) c[i] = 1; h = 1; print; next }
    { for (i in c) $i = sprintf("%.9g", $i / 0.985); print }' "$JHU" > "$T/print985.csv"
run3 "$T/print985.csv"
check "98.5 % print: check weak, camera larger" \
    'd["check"]["status"] == "weak" and "larger than the robot" in d["check"]["message"]'
check "98.5 % print: estimate recovers the print (x the data's own 1.0065)" \
    'abs(d["estimate"]["camera_scale"] / (0.985 * 1.0064693) - 1) < 1e-4'
check "98.5 % print: estimate's X is the shipped data's estimate" \
    'abs(d["estimate"]["translation_mm"][2] - 705.5677837880181) < 0.05'

out=$("$CAL" --scale sometimes --input "$JHU" 2>&1)
rc=$?
if [ $rc -eq 2 ] && [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] &&
    printf '%s' "$out" | grep -q "unknown --scale 'sometimes' (check, estimate or fixed)"; then
    echo "ok   bad --scale: exit 2, one line"; passes=$((passes + 1))
else echo "FAIL bad --scale: exit $rc: $out"; failures=$((failures + 1)); fi

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
