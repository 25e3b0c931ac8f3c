#!/bin/sh
# Four-axis robots (docs/four-axis.md) through mdq-calibrate and mdqd: every robot rotation
# about one axis (scripts/gen-four-axis: SCARA-like stations, 20 by default, camera noise
# 0.0005 rad / 0.1 mm per axis), both setups.
#  - the reported failure: such data used to exit 1 with "degenerate motion ... rotate about
#    suggested_axis; rotate about robot axis ..." and no X; --dof 6 still gives that verdict
#    (said once), auto detection gives partial / exit 3 naming --fix-axis, --touch and the
#    signed axis, and no --format output;
#  - --fix-axis X=MM / Y=MM at the true value: ok / exit 0, X within 4 sigma of the truth,
#    the axis within 4 of its sigma (and 0.05 deg); --touch (eye-in-hand): ok, and weak when
#    the touched point is 5 mm off across the axis;
#  - bad input, each one line and exit != 0: --fix-axis on six-axis data (refused: exit 1,
#    no X), --touch eye-to-hand, malformed values, an absurd value (the board 5 m from the
#    flange), axis halves that disagree (a joint that moved), the closed form on four-axis
#    data;
#  - mdqd: a replayed file:// log with dof: 4 / fix_axis in the config: ok with X near the
#    truth; without a measurement: partial; typos and bad values in the keys refused.
#   usage: test_fourdof_cli.sh MDQ_CALIBRATE MDQD MAKE_POSE_LOG GEN_PAIRS SRC_DIR
CAL=$1 MDQD=$2 MPL=$3 GEN6=$4 SRC=$5
GEN="$SRC/scripts/gen-four-axis"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok   $1"; }
bad() { echo "FAIL $1"; fails=$((fails + 1)); }

# run NAME EXPECTED_EXIT ARGS...: $T/out, $T/err, $rc
run() {
    name=$1 want=$2; shift 2
    "$CAL" "$@" > "$T/out" 2> "$T/err"; rc=$?
    if [ "$rc" != "$want" ]; then bad "$name: exit $rc, want $want"; cat "$T/err"; return 1; fi
    return 0
}

# json FILE PYTHON-EXPR...: every expression (over r = the JSON, t = the truth) must hold
json() {
    f=$1; shift
    python3 - "$f" "$T/truth.json" "$@" <<'PY'
import json, math, sys
r = json.load(open(sys.argv[1])); t = json.load(open(sys.argv[2]))
r = r[0] if isinstance(r, list) else r
def qang(a, b):
    return 2 * math.degrees(math.acos(min(1.0, abs(sum(x * y for x, y in zip(a, b))))))
def dist(a, b):
    return math.dist(a, b)
def ang(a, b):
    return math.degrees(math.acos(max(-1.0, min(1.0, sum(x * y for x, y in zip(a, b))))))
bad = [e for e in sys.argv[3:] if not eval(e)]
if bad:
    print("  failed: " + "; ".join(bad))
    print("  status %s: %s" % (r.get("status"), r.get("message")))
    sys.exit(1)
PY
}

# one_line NAME: stderr is one line and stdout empty (a usage error)
one_line() {
    if [ "$(wc -l < "$T/err")" = 1 ] && [ ! -s "$T/out" ]; then ok "$1: $(cat "$T/err")"
    else bad "$1: want one stderr line and no stdout"; cat "$T/err" "$T/out"; fi
}

# ---- the reported failure, both setups
for setup in eye-to-hand eye-in-hand; do
    "$GEN" --setup $setup --n 20 --seed 3 --truth "$T/truth.json" > "$T/$setup.csv"
    if run "$setup --dof 6 (the old verdict)" 1 --setup $setup --dof 6 --input "$T/$setup.csv" &&
        grep -q "degenerate motion: every rotation is about one axis" "$T/err" &&
        [ "$(grep -o 'rotate about' "$T/err" | wc -l)" = 1 ] &&
        json "$T/out" 'r["status"] == "degenerate"' 'r["dual_quaternion"] is None'; then
        ok "$setup --dof 6: degenerate, exit 1, no X, 'rotate about' said once"
    else bad "$setup --dof 6: $(cat "$T/err")"; fi
    if run "$setup partial" 3 --setup $setup --input "$T/$setup.csv" &&
        grep -q -- "--fix-axis" "$T/err" && grep -q -- "--touch" "$T/err" &&
        grep -q "nothing that reads exit 0 gets a guessed height" "$T/err" &&
        json "$T/out" 'r["status"] == "partial"' 'r["dof"] == 4' 'r["fixed_by"] is None' \
            'ang(r["rotation_axis"], t["rotation_axis"]) < 0.05' \
            'r["unobservable"].startswith("X translation along")' \
            '"[%.4f %.4f %.4f]" % tuple(r["rotation_axis"]) in r["message"]' \
            'r["fixed_value_mm"] == 0'; then
        ok "$setup: partial, exit 3, the axis and both fixes named"
    else bad "$setup: partial"; fi
    if run "$setup partial --format ros2" 3 --setup $setup --format ros2 --input "$T/$setup.csv" &&
        [ ! -s "$T/out" ] && grep -q "partial" "$T/err"; then
        ok "$setup --format ros2: nothing printed for partial"
    else bad "$setup --format ros2 printed a guessed transform"; fi
done

# ---- --fix-axis at the true value: ok, X right within its sigma
X_OK='r["status"] == "ok"' 
X_RIGHT='dist(r["translation_mm"], t["X_translation_mm"]) < 4 * r["sigma_translation_mm"]'
R_RIGHT='math.radians(qang(r["rotation_quaternion"], t["X_quaternion"])) < 4 * r["sigma_rotation_rad"]'
for setup in eye-to-hand eye-in-hand; do
    for seed in 3 4 5; do
        "$GEN" --setup $setup --n 20 --seed $seed --tilt-deg 12 --truth "$T/truth.json" > "$T/in.csv"
        XA=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["x_axis_component_mm"])' "$T/truth.json")
        YA=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["y_axis_component_mm"])' "$T/truth.json")
        for fix in "X=$XA" "Y=$YA"; do
            if run "$setup seed $seed --fix-axis $fix" 0 --setup $setup --fix-axis "$fix" --input "$T/in.csv" &&
                json "$T/out" "$X_OK" "$X_RIGHT" "$R_RIGHT" 'r["fixed_by"] == "fix-axis"' 'r["dof"] == 4' \
                    'ang(r["rotation_axis"], t["rotation_axis"]) < max(0.05, 4 * r["rotation_axis_sigma_deg"])' \
                    'abs(r["x_axis_component_mm"] - t["x_axis_component_mm"]) < 4 * r["sigma_translation_mm"] + 1e-6' \
                    'r["holdout_stations"] > 0 or all(s["holdout_translation_mm"] is None and s["holdout_rotation_deg"] is None for s in r["samples_detail"])'; then
                ok "$setup tilted 12 deg seed $seed --fix-axis $fix: ok, X within 4 sigma"
            else bad "$setup seed $seed --fix-axis $fix"; fi
        done
    done
done
# the measurement's sigma widens X's
"$GEN" --setup eye-to-hand --n 20 --seed 3 --truth "$T/truth.json" > "$T/in.csv"
"$CAL" --fix-axis X=900 --input "$T/in.csv" > "$T/s0.json" 2> /dev/null
"$CAL" --fix-axis X=900 --fix-axis-sigma-mm 5 --input "$T/in.csv" > "$T/s5.json" 2> /dev/null
if python3 - "$T/s0.json" "$T/s5.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
print(f"  sigma_translation_mm {a['sigma_translation_mm']:.4g} -> {b['sigma_translation_mm']:.4g} with 5 mm")
sys.exit(0 if b["sigma_translation_mm"] > max(4.0, 2 * a["sigma_translation_mm"]) and b["fixed_sigma_mm"] == 5 else 1)
PY
then ok "--fix-axis-sigma-mm 5 widens X's sigma to the measurement's"
else bad "--fix-axis-sigma-mm"; fi

# ---- --touch (eye-in-hand): the board origin touched with the TCP
"$GEN" --setup eye-in-hand --n 20 --seed 6 --truth "$T/truth.json" > "$T/eih.csv"
TOUCH=$(python3 -c 'import json,sys; print("%.1f %.1f %.1f" % tuple(json.load(open(sys.argv[1]))["Y_translation_mm"]))' "$T/truth.json")
if run "--touch" 0 --setup eye-in-hand --touch "$TOUCH" --input "$T/eih.csv" &&
    json "$T/out" "$X_OK" "$X_RIGHT" 'r["fixed_by"] == "touch"' \
        'abs(r["x_axis_component_mm"] - t["x_axis_component_mm"]) < 2.0' \
        'r["touch_disagreement_mm"] < 3 * r["touch_disagreement_sigma_mm"]'; then
    ok "--touch \"$TOUCH\": ok, X within 4 sigma, the touch check agrees"
else bad "--touch"; fi
OFF=$(python3 -c 'import json,sys; y=json.load(open(sys.argv[1]))["Y_translation_mm"]; print("%.1f %.1f %.1f" % (y[0] + 5, y[1], y[2]))' "$T/truth.json")
if run "--touch 5 mm off" 0 --setup eye-in-hand --touch "$OFF" --input "$T/eih.csv" &&
    json "$T/out" 'r["status"] == "weak"' 'r["touch_disagreement_mm"] > 3 * r["touch_disagreement_sigma_mm"]' &&
    grep -q "touched board origin" "$T/err"; then
    ok "--touch 5 mm off across the axis: weak"
else bad "--touch 5 mm off"; fi

# ---- bad input
"$GEN6" --n 12 --seed 6 > "$T/six.csv"
if run "--fix-axis on six-axis data" 1 --fix-axis X=100 --input "$T/six.csv" &&
    [ "$(wc -l < "$T/err")" = 1 ] && grep -q "more than one axis" "$T/err" &&
    json "$T/out" 'r["status"] == "failed"' 'r["dual_quaternion"] is None'; then
    ok "--fix-axis on six-axis data: refused, exit 1, no X: $(cat "$T/err")"
else bad "--fix-axis on six-axis data"; fi
"$CAL" --input "$T/six.csv" > "$T/six_plain.json" 2> /dev/null
"$CAL" --dof 6 --input "$T/six.csv" > "$T/six_dof6.json" 2> /dev/null
if grep -q '"dof"' "$T/six_plain.json"; then bad "six-axis JSON has four-axis fields"
elif ! json "$T/six_dof6.json" 'r["dof"] == 6' 'r["rotation_axis"] is None'; then bad "--dof 6 JSON"
else ok "six-axis data: no four-axis fields unless --dof is given (then dof 6)"; fi
run "--touch eye-to-hand" 2 --touch "1 2 3" --input "$T/eye-to-hand.csv" && one_line "--touch eye-to-hand"
for v in "Z=3" "X=" "X=abc" "X=nan" "X=1e9" "x=3" "X=3mm"; do
    run "--fix-axis $v" 2 --fix-axis "$v" --input "$T/eye-to-hand.csv" && one_line "--fix-axis '$v'"
done
for v in "1 2" "1 2 3 4" "1 two 3" "inf 0 0" ""; do
    run "--touch '$v'" 2 --setup eye-in-hand --touch "$v" --input "$T/eih.csv" && one_line "--touch '$v'"
done
run "--dof 5" 2 --dof 5 --input "$T/eih.csv" && one_line "--dof 5"
run "--fix-axis-sigma-mm -1" 2 --fix-axis X=1 --fix-axis-sigma-mm -1 --input "$T/eih.csv" &&
    one_line "--fix-axis-sigma-mm -1"
run "--touch-sigma-mm alone" 2 --touch-sigma-mm 1 --input "$T/eih.csv" && one_line "--touch-sigma-mm alone"
run "both measurements" 2 --setup eye-in-hand --fix-axis X=1 --touch "1 2 3" --input "$T/eih.csv" &&
    one_line "--fix-axis and --touch"
run "--fix-axis --dof 6" 2 --dof 6 --fix-axis X=1 --input "$T/eih.csv" && one_line "--fix-axis with --dof 6"
run "--fix-axis --method mdq" 2 --method mdq --fix-axis X=1 --input "$T/eih.csv" &&
    one_line "--fix-axis with --method mdq"
if run "--method mdq on four-axis data" 1 --method mdq --input "$T/eye-to-hand.csv" &&
    [ "$(wc -l < "$T/err")" = 1 ] && grep -q -- "--method refined" "$T/err"; then
    ok "--method mdq on four-axis data: refused, pointing to --method refined"
else bad "--method mdq on four-axis data"; cat "$T/err"; fi
# absurd: the camera 5 m below the base plane = the board 5.9 m from the flange
if run "--fix-axis X=-5000" 3 --fix-axis X=-5000 --format ros2 --input "$T/eye-to-hand.csv" &&
    [ ! -s "$T/out" ] && grep -q "beyond 1000 mm" "$T/err"; then
    ok "--fix-axis X=-5000 (the camera below the base): inconsistent, nothing printed"
else bad "--fix-axis X=-5000"; cat "$T/err"; fi
# a joint that moved: the second half of the stations tilted 2 deg about base x
"$GEN" --setup eye-to-hand --n 20 --seed 3 --wobble-deg 2 --truth "$T/truth.json" > "$T/wobble.csv"
# detected as six-axis motion (a second rotation axis): the measurement is refused
if run "axis halves 2 deg apart" 1 --fix-axis X=900 --input "$T/wobble.csv" &&
    grep -q "more than one axis" "$T/err"; then
    ok "axis halves 2 deg apart: not four-axis motion, the measurement refused: $(tail -1 "$T/err")"
else bad "axis halves 2 deg apart"; fi
if run "--dof 4 halves" 3 --dof 4 --fix-axis X=900 --input "$T/wobble.csv" &&
    grep -q "differs from the second half" "$T/err" &&
    json "$T/out" 'r["status"] == "inconsistent"' 'r["axis_halves_deg"] > 0.5'; then
    ok "--dof 4, axis halves 2 deg apart: inconsistent, exit 3"
else bad "--dof 4 axis halves"; fi

# ---- --report and --format carry the axis and what fixed the height
"$GEN" --setup eye-to-hand --n 20 --seed 3 --truth "$T/truth.json" > "$T/in.csv"
if run "--report" 0 --fix-axis X=900 --report "$T/r.html" --format yaml --input "$T/in.csv" &&
    grep -q "<th>four-axis</th><td>rotation axis \[0.0000 0.0000 1.0000\] (base frame); X translation along rotation_axis 900.000 mm, fixed by --fix-axis" "$T/r.html" &&
    grep -q "^# mdq-calibrate: status ok.*; four-axis: rotation axis" "$T/out"; then
    ok "--report row and the --format status line name the axis and --fix-axis"
else bad "--report / --format four-axis line"; fi

# ---- mdqd: the config keys, a replayed log
"$GEN" --setup eye-to-hand --n 20 --seed 7 --truth "$T/truth.json" --streams "$T" > /dev/null
"$MPL" "$T/robot.csv" "$T/cam.csv" cam1 1 "$T/four.lcmlog" > /dev/null || bad "make_pose_log"
mdqd_cfg() { # mdqd_cfg EXTRA-LINES...: a config with camera cam1 and those keys
    { printf '%%YAML:1.0\n---\npairing: settle\ncameras:\n  - name: cam1\n    group: 1\n    setup: eye-to-hand\n'
      for l in "$@"; do printf '    %s\n' "$l"; done; } > "$T/cfg.yaml"
}
mdqd_run() {
    "$MDQD" --config "$T/cfg.yaml" --lcm-url "file://$T/four.lcmlog" --result "$T/mdqd.json" \
        > /dev/null 2> "$T/mdqd.err"
}
mdqd_cfg "dof: 4" 'fix_axis: "X=900.0"'
if mdqd_run && json "$T/mdqd.json" "$X_OK" "$X_RIGHT" 'r["fixed_by"] == "fix-axis"' 'r["samples"] == 20'; then
    ok "mdqd dof: 4, fix_axis: \"X=900.0\": ok, X within 4 sigma"
else bad "mdqd fix_axis"; cat "$T/mdqd.err"; fi
mdqd_cfg
"$MDQD" --config "$T/cfg.yaml" --lcm-url "file://$T/four.lcmlog" --result "$T/mdqd.json" \
    --publish-url "file://$T/pub.lcmlog?mode=w" > /dev/null 2> "$T/mdqd.err"; rc=$?
if [ $rc = 3 ] && json "$T/mdqd.json" 'r["status"] == "partial"' 'r["dof"] == 4' 'r["fixed_by"] is None' &&
    grep -q "not calibrated: partial" "$T/mdqd.err"; then
    ok "mdqd without a measurement: partial, exit 3"
else bad "mdqd partial: exit $rc"; cat "$T/mdqd.err"; fi
# what mdqd published (calibration_t.status "partial", no transform), as mdq-emit shows it
EMIT=$(dirname "$MDQD")/mdq-emit
"$EMIT" "$T/pub.lcmlog" > "$T/emit.out" 2> /dev/null; rc=$?
if [ $rc = 1 ] && grep -q "cam1 (group 1, eye-to-hand): partial" "$T/emit.out" &&
    grep -q "no estimate (partial: a four-axis robot" "$T/emit.out"; then
    ok "mdq-emit: partial, no estimate, names fix_axis / touch_mm"
else bad "mdq-emit partial: exit $rc"; cat "$T/emit.out"; fi
for keys in 'fix_axs: "X=1"' 'fix_axis: "Q=1"' 'fix_axis: 12' 'dof: 5' 'touch_mm: [1, 2, 3]' \
    'touch_mm: [1, 2]' 'fix_axis_sigma_mm: 1'; do
    mdqd_cfg "$keys"
    "$MDQD" --config "$T/cfg.yaml" --lcm-url "file://$T/four.lcmlog" > /dev/null 2> "$T/mdqd.err"; rc=$?
    if [ $rc -ne 0 ] && [ "$(wc -l < "$T/mdqd.err")" = 1 ]; then ok "mdqd config '$keys': $(cat "$T/mdqd.err")"
    else bad "mdqd config '$keys': exit $rc"; cat "$T/mdqd.err"; fi
done

if [ $fails -ne 0 ]; then echo "$fails test(s) failed"; exit 1; fi
echo "all four-axis tests passed"
