#!/bin/sh
# test_drift_mdqd.sh - mdqd --reference: a reference from a drift-free 30-station mdq-sim log;
# a log whose camera ca_1 is bumped by 0.3 deg / 1 mm from station 12 on (mdq-sim --bump) is
# detected ("drift", change_sample within 2 of 12, the change of X within 30 %, drift_t on
# MDQ_DRIFT), a drift-free log with other seeds never fires, ca_2 (no reference) has no
# "drift" object, and bad references are refused at start (one line, exit 1). After the alarm
# the calibration is fitted from the change point on: --result, the last calibration_t and a
# journal replay give the bumped (second) X within 3 of its sigmas, the first X far outside.
# usage: test_drift_mdqd.sh BIN_DIR SRC_DIR
set -u
BIN=$1
SRC=$2
EX=$SRC/examples
. "$(dirname "$0")/testlib.sh"
sim() { # seed out [bump]
    "$BIN/mdq-sim" --out "$T/$2.lcmlog" --truth "$T/$2.json" --board "$EX/sim_board.yaml" \
        --intrinsics "$EX/sim_camera.yaml" --stations 30 --seed "$1" ${3:+--bump "$3"} 2> /dev/null
}
sim 5 ref && sim 6 bumped "12 0.3 1" && sim 7 clean1 && sim 8 clean2 || fail sim "mdq-sim failed"
"$BIN/mdqd" --lcm-url "file://$T/ref.lcmlog?speed=0" --config "$EX/mdqd.yaml" --quiet \
    --result "$T/ref_result.json" || fail reference "mdqd failed"

run() { # log result
    "$BIN/mdqd" --lcm-url "file://$T/$1.lcmlog?speed=0" --config "$EX/mdqd.yaml" --quiet \
        --reference "ca_1=$T/ref_result.json" --result "$T/$2" \
        --publish-url "file://$T/$1.pub.lcmlog?mode=w" 2> "$T/$1.err"
}
run bumped b.json
rc=$?
out=$(python3 - "$T/b.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
d = r[0]["drift"]
ok = (d["state"] == "drift" and abs(d["change_sample"] - 12) <= 2 and
      d["detected_sample"] >= d["change_sample"] and d["detected_sample"] - 12 < 5 and
      abs(d["rotation_deg"] / 0.3 - 1) < 0.3 and abs(d["translation_mm"] - 1) < 0.3 and
      "drift" not in r[1])
print("%d change %s detected %s %.3f deg %.3f mm" % (ok, d["change_sample"], d["detected_sample"],
      d["rotation_deg"], d["translation_mm"]))
PY
)
case "$out" in
1*) [ $rc = 0 ] && grep -q "ca_1 (group 1): drift against" "$T/bumped.err" &&
        pass "bumped log: ${out#1 }" || fail "bumped log" "exit $rc: $(cat "$T/bumped.err")" ;;
*) fail "bumped log" "$out" ;;
esac
# after the alarm: the fit from fit_from_sample on gives the second X (X B, B = mdq-sim's bump:
# 0.3 deg about (0.6, 0.8, 0), 1 mm along (0, 0.6, 0.8), camera frame); the same from --result,
# the last calibration_t published, and a replay of the journal (the live log again: its
# samples are duplicates, every sample comes from the journal)
mkdir "$T/j"
jrun() { # result
    "$BIN/mdqd" --lcm-url "file://$T/bumped.lcmlog?speed=0" --config "$EX/mdqd.yaml" --quiet \
        --reference "ca_1=$T/ref_result.json" --result "$T/$1" --journal "$T/j" \
        --publish-url "file://$T/$1.pub.lcmlog?mode=w" 2> "$T/$1.err"
}
jrun live.json && jrun replay.json || fail "journal runs" "$(cat "$T/live.json.err")"
"$BIN/mdq-emit" --lcm-url "file://$T/live.json.pub.lcmlog?speed=0" --json > "$T/pub.json" 2> /dev/null
second_x() { # truth result.json [published.json]
    python3 - "$@" <<'PY'
import json, math, sys
def qmul(a, b):
    w1, x1, y1, z1 = a; w2, x2, y2, z2 = b
    return [w1*w2 - x1*x2 - y1*y2 - z1*z2, w1*x2 + x1*w2 + y1*z2 - z1*y2,
            w1*y2 - x1*z2 + y1*w2 + z1*x2, w1*z2 + x1*y2 - y1*x2 + z1*w2]
def dmul(a, b):
    return qmul(a[:4], b[:4]) + [p + q for p, q in zip(qmul(a[:4], b[4:]), qmul(a[4:], b[:4]))]
def trans(x):
    return qmul([2 * v for v in x[4:]], [x[0], -x[1], -x[2], -x[3]])[1:]
def apart(a, b):
    e = qmul([a[0], -a[1], -a[2], -a[3]], b[:4])
    return 2 * math.acos(min(1.0, abs(e[0]))), math.dist(trans(a), trans(b))
X1 = json.load(open(sys.argv[1]))["cameras"][0]["T_robot_cam"]["dual_quaternion"]
h = math.radians(0.3) / 2
q = [math.cos(h), 0.6 * math.sin(h), 0.8 * math.sin(h), 0.0]
X2 = dmul(X1, q + [0.5 * v for v in qmul([0.0, 0.0, 0.6, 0.8], q)])
r = json.load(open(sys.argv[2]))[0]
d = r["drift"]
X = r["dual_quaternion"]
sr, st = r["sigma_rotation_rad"], r["sigma_translation_mm"]
a2, t2 = apart(X2, X)
a1, t1 = apart(X1, X)
ok = (d["state"] == "drift" and d["fit_from_sample"] == d["change_sample"] and
      r["samples"] == d["samples"] - d["fit_from_sample"] and r["status"] in ("ok", "weak") and
      a2 < 3 * sr and t2 < 3 * st and (a1 > 10 * sr or t1 > 10 * st))
if len(sys.argv) > 3:
    c = [c for c in json.load(open(sys.argv[3]))["calibrations"] if c["camera"] == "ca_1"][-1]
    ok = ok and c["dual_quaternion"] == X and c["samples"] == r["samples"]
print("%d fit from %d (%d samples): second X %.2f / %.2f sigmas, first X %.1f / %.1f sigmas" % (
      ok, d["fit_from_sample"], r["samples"], a2 / sr, t2 / st, a1 / sr, t1 / st))
PY
}
out=$(second_x "$T/bumped.json" "$T/live.json" "$T/pub.json")
case "$out" in
1*) grep -q "calibrating from sample" "$T/live.json.err" && pass "refit after the alarm: ${out#1 }" ||
        fail "refit after the alarm" "no stderr line: $(cat "$T/live.json.err")" ;;
*) fail "refit after the alarm" "$out" ;;
esac
out=$(second_x "$T/bumped.json" "$T/replay.json")
case "$out" in
1*) cmp -s "$T/live.json" "$T/replay.json" && pass "journal replay: the same result (${out#1 })" ||
        fail "journal replay" "differs from the live result" ;;
*) fail "journal replay" "$out" ;;
esac

# drift_t on MDQ_DRIFT: the last one says drift, one per accepted ca_1 sample
if "$BIN/mdq-emit" --lcm-url "file://$T/bumped.pub.lcmlog?speed=0" --json > "$T/emit.json" 2> "$T/emit.err" &&
    python3 - "$T/emit.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))["drift"]
sys.exit(0 if len(d) == 1 and d[0]["camera"] == "ca_1" and d[0]["state"] == "drift" and
         d[0]["samples"] == 30 else 1)
PY
then pass "drift_t on MDQ_DRIFT (mdq-emit --json)"
else fail "drift_t" "$(cat "$T/emit.err") $(head -c 300 "$T/emit.json")"; fi

# the config's reference: key (relative to the config file) does the same as --reference
cp "$EX/sim_camera.yaml" "$EX/sim_board.yaml" "$T/"
sed 's|^    board: sim_board.yaml$|&|' "$EX/mdqd.yaml" | awk '{print} /^    board: sim_board.yaml$/ && !done {print "    reference: ref_result.json"; done=1}' > "$T/ref.yaml"
"$BIN/mdqd" --lcm-url "file://$T/bumped.lcmlog?speed=0" --config "$T/ref.yaml" --quiet \
    --result "$T/bc.json" 2> /dev/null
if python3 -c "import json,sys; r=json.load(open(sys.argv[1])); sys.exit(0 if r[0]['drift']['state']=='drift' and r[0]['drift']['change_sample']==json.load(open(sys.argv[2]))[0]['drift']['change_sample'] and 'drift' not in r[1] else 1)" "$T/bc.json" "$T/b.json"
then pass "config reference: as --reference"
else fail "config reference" "$(head -c 300 "$T/bc.json")"; fi

for log in clean1 clean2; do
    run $log c.json
    rc=$?
    st=$(python3 -c "import json,sys; d=json.load(open(sys.argv[1]))[0]['drift']; print(d['state'], d['change_sample'], d['samples'])" "$T/c.json")
    [ $rc = 0 ] && [ "$st" = "consistent None 30" ] && ! grep -q drift "$T/$log.err" &&
        pass "drift-free log $log: $st" || fail "drift-free log $log" "exit $rc, $st"
done

refused() { # name expected args...
    name=$1; want=$2; shift 2
    "$BIN/mdqd" --lcm-url "file://$T/clean1.lcmlog?speed=0" --config "$EX/mdqd.yaml" --quiet "$@" \
        > /dev/null 2> "$T/err"
    rc=$?
    [ $rc = 2 ] && [ "$(wc -l < "$T/err")" = 1 ] && grep -q -- "$want" "$T/err" &&
        pass "refused: $name" || fail "refused: $name" "exit $rc: $(cat "$T/err")"
}
sed 's/"sigma_translation_mm": [^,]*/"sigma_translation_mm": null/' "$T/ref_result.json" > "$T/nosig.json"
refused "without sigma" "nosig.json: a reference without sigma" --reference "ca_1=$T/nosig.json"
sed 's/"setup": "eye-to-hand"/"setup": "eye-in-hand"/' "$T/ref_result.json" > "$T/eih.json"
refused "another setup" "eih.json: is eye-in-hand, not eye-to-hand" --reference "ca_1=$T/eih.json"
sed 's/"robot_units": "mm"/"robot_units": "m"/; s/"cam_units": "mm"/"cam_units": "m"/' "$T/ref_result.json" > "$T/m.json"
refused "other units" "m.json: units m / m (robot / camera), not mm / mm" --reference "ca_1=$T/m.json"
sed 's/"camera": "ca_1"/"camera": "ca_9"/' "$T/ref_result.json" > "$T/cam.json"
refused "another camera" "no calibration for camera \"ca_1\"" --reference "ca_1=$T/cam.json"
refused "no such camera" "no camera ca_7 configured" --reference "ca_7=$T/ref_result.json"
refused "malformed" "expected CAMERA\[:GROUP\]=FILE" --reference "$T/ref_result.json"
[ $failures = 0 ] || { echo "$failures failure(s)"; exit 1; }
