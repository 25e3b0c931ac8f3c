#!/bin/sh
# test_trust_cli.sh - end to end: mdq-calibrate's statuses, exit codes, messages and
# fields on real data (the shipped jhu pairs, the ETH streams) and synthetic data, every
# convention / unit misuse, --outliers, and mdq-emit / mdqd on a calibration with too few
# samples. Inputs come from tests/trust_pairs.py (independent maths) and shipped data.
# usage: test_trust_cli.sh MDQ-CALIBRATE MDQD MDQ-EMIT MDQ-SIM SOURCE_DIR
set -u
CAL=$1 MDQD=$2 EMIT=$3 SIM=$4 SRC=$5
PY="python3 $SRC/tests/trust_pairs.py"
JHU=$SRC/examples/jhu_pairs.csv
ETH=$SRC/tests/data/ethz_robot_arm_real
. "$(dirname "$0")/testlib.sh"
passes=0
pass() { echo "ok   $1"; passes=$((passes + 1)); }

# field.py JSON EXPR: prints eval(EXPR) with d = the document
cat > "$T/field.py" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
print(eval(sys.argv[2]))
EOF
field() { python3 "$T/field.py" "$1" "$2" 2>/dev/null; }

# expect NAME WANT_EXIT WANT_STATUS GREP -- ARGS...: run mdq-calibrate, check exit code,
# status and that the message (JSON and stderr) contains GREP.
expect() {
    name=$1 want_rc=$2 want_status=$3 want_msg=$4
    shift 5
    "$CAL" "$@" > "$T/out.json" 2> "$T/err.txt"
    rc=$?
    if [ "$rc" != "$want_rc" ]; then
        fail "$name" "exit $rc, want $want_rc ($(head -c 300 "$T/err.txt"))"; return
    fi
    if [ "$want_rc" = 1 ] || [ "$want_rc" = 2 ]; then
        if [ -s "$T/out.json" ]; then fail "$name" "printed something on stdout"; return; fi
        if ! grep -q -- "$want_msg" "$T/err.txt"; then
            fail "$name" "stderr lacks '$want_msg': $(cat "$T/err.txt")"; return; fi
        pass "$name"; return
    fi
    st=$(field "$T/out.json" 'd["status"]')
    if [ "$st" != "$want_status" ]; then
        fail "$name" "status '$st', want '$want_status' ($(field "$T/out.json" 'd["message"]'))"
        return
    fi
    msg=$(field "$T/out.json" 'd["message"]')
    case "$msg" in
        *"$want_msg"*) ;;
        *) fail "$name" "message '$msg' lacks '$want_msg'"; return ;;
    esac
    if [ "$want_rc" = 3 ] && ! grep -q -- "$want_msg" "$T/err.txt"; then
        fail "$name" "exit 3 without the message on stderr"; return
    fi
    pass "$name ($st: $msg)"
}

# ---------------------------------------------------------------- jhu, real --------
# the shipped pairs carry a 0.64 % +- 0.2 % camera scale (3.2 sigma; diagnosis.scale agrees,
# 0.68 %): weak by default, ok without the check (judge_scale.h)
expect "jhu as shipped: weak (camera scale)" 0 weak "camera translations are 0.64 % +- 0.2 % smaller" -- --units m --input "$JHU"
expect "jhu --scale fixed: ok" 0 ok "ok" -- --units m --scale fixed --input "$JHU"
conv=$(field "$T/out.json" 'd["diagnosis"]["convention"]')
[ "$conv" = given ] && pass "jhu diagnosis: given" || fail "jhu diagnosis" "convention $conv"
[ "$(field "$T/out.json" 'd["transform"] + " " + d["Y_transform"]')" = "T_robot_cam T_ee_target" ] \
    && pass "jhu names its transforms" || fail "jhu transforms" "$(field "$T/out.json" 'd["transform"]')"
expect "jhu --setup eye-in-hand: inconsistent" 3 inconsistent "--setup eye-to-hand" -- \
    --units m --setup eye-in-hand --input "$JHU"
[ "$(field "$T/out.json" 'd["diagnosis"]["convention"]')" = eye-to-hand ] \
    && pass "jhu wrong setup: diagnosis names eye-to-hand" || fail "jhu wrong setup diagnosis" \
    "$(field "$T/out.json" 'd["diagnosis"]')"
[ "$(field "$T/out.json" 'd["dual_quaternion"] is not None')" = True ] \
    && pass "inconsistent still prints the JSON" || fail "inconsistent JSON" "no dual_quaternion"
expect "jhu --invert-robot: inconsistent" 3 inconsistent "invert-robot" -- \
    --units m --invert-robot --input "$JHU"
expect "jhu --invert-cam: inconsistent" 3 inconsistent "--invert-cam" -- \
    --units m --invert-cam --input "$JHU"
# Both sides inverted is the given model with X and Y exchanged (E^-1 Y' = X' C^-1 is
# E X' = Y' C): it fits exactly like the right one, so the fit cannot refuse it, and the
# noise cannot tell it either (correct poses with camera noise rigid in the camera frame
# are inverted poses with noise rigid in the target frame; docs/diagnosis.md): status ok,
# no hint. What it returns is the right run's Y reported as X; the test pins both.
expect "jhu both inverted: ok, undetectable" 0 ok "ok" -- \
    --units m --invert-robot --invert-cam --input "$JHU"
"$CAL" --units m --input "$JHU" > "$T/right.json" 2>/dev/null
"$CAL" --units m --invert-robot --invert-cam --input "$JHU" > "$T/both.json" 2>/dev/null
cat > "$T/swap.py" <<'EOF'
import json, math, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
y, x = a["Y_dual_quaternion"], b["dual_quaternion"]
d = abs(sum(p * q for p, q in zip(y[:4], x[:4])))
def t(v):
    q, e = v[:4], v[4:]
    c = [q[0], -q[1], -q[2], -q[3]]
    m = [e[0]*c[0] - e[1]*c[1] - e[2]*c[2] - e[3]*c[3], e[0]*c[1] + e[1]*c[0] + e[2]*c[3] - e[3]*c[2],
         e[0]*c[2] - e[1]*c[3] + e[2]*c[0] + e[3]*c[1], e[0]*c[3] + e[1]*c[2] - e[2]*c[1] + e[3]*c[0]]
    return [2 * m[1], 2 * m[2], 2 * m[3]]
ang = 2 * math.degrees(math.acos(min(1.0, d)))
print("%.3f %.3f" % (ang, math.dist(t(x), t(y))))
EOF
swap=$(python3 "$T/swap.py" "$T/right.json" "$T/both.json")
python3 -c "a, t = map(float, '$swap'.split()); import sys; sys.exit(0 if a < 2 and t < 25 else 1)" 2>/dev/null \
    && pass "jhu both inverted = X and Y exchanged (X vs right Y: $swap deg mm), a documented limit" \
    || fail "jhu both inverted" "X vs the right run's Y: $swap"
expect "jhu without --units m: inconsistent" 3 inconsistent "pass --units m" -- --input "$JHU"
expect "jhu robot m, camera read as mm: inconsistent" 3 inconsistent "pass --cam-units m" -- \
    --robot-units m --input "$JHU"
expect "jhu camera m, robot read as mm: inconsistent" 3 inconsistent "pass --robot-units m" -- \
    --cam-units m --input "$JHU"
expect "jhu --method mdq: ok" 0 ok "ok" -- --units m --method mdq --input "$JHU"
expect "jhu --method mdq --setup eye-in-hand: inconsistent" 3 inconsistent "--setup eye-to-hand" -- \
    --units m --method mdq --setup eye-in-hand --input "$JHU"

# ---------------------------------------------------------------- outliers ---------
"$CAL" --units m --input "$JHU" > "$T/auto.json" 2> "$T/auto.err"
"$CAL" --units m --outliers off --input "$JHU" > "$T/off.json" 2> "$T/off.err"
na=$(field "$T/auto.json" 'len(d["rejected_lines"])')
lines=$(field "$T/auto.json" '",".join(str(x) for x in d["rejected_lines"])')
flagged=$(field "$T/auto.json" '",".join(str(s["line"]) for s in d["samples_detail"] if s["outlier"])')
if [ "${na:-0}" -ge 1 ] && [ "$lines" = "$flagged" ] && grep -q "rejected $na of 42 stations" "$T/auto.err"; then
    pass "--outliers auto lists rejected lines $lines (JSON and one stderr line)"
else
    fail "--outliers auto" "rejected '$lines' flagged '$flagged' stderr '$(cat "$T/auto.err")'"
fi
if [ "$(field "$T/off.json" 'len(d["rejected_lines"]) + d["outliers"]')" = 0 ] && ! grep -q rejected "$T/off.err"; then
    pass "--outliers off keeps every station"
else
    fail "--outliers off" "$(field "$T/off.json" 'd["rejected_lines"]')"
fi
"$CAL" --units m --outlier-threshold 2 --input "$JHU" > "$T/k2.json" 2>/dev/null
n2=$(field "$T/k2.json" 'len(d["rejected_lines"])')
[ "${n2:-0}" -ge "${na:-0}" ] && pass "--outlier-threshold 2 rejects at least as many ($n2)" \
    || fail "--outlier-threshold 2" "$n2 < $na"
expect "bad --outliers" 2 "" "--outliers" -- --outliers maybe --input "$JHU"
expect "bad --outlier-threshold" 2 "" "--outlier-threshold" -- --outlier-threshold 0 --input "$JHU"
expect "bad --robot-units" 2 "" "--robot-units" -- --robot-units inch --input "$JHU"

# ---------------------------------------------------------------- ETH, real --------
$PY eth "$ETH/robot_arm_complete_bag_color_and_ir_base_link_sr300_hinge.csv" \
    "$ETH/robot_arm_complete_bag_color_and_ir_target_ir.csv" --every 20 > "$T/eth.csv"
expect "ETH as recorded (camera-in-target): inconsistent" 3 inconsistent "--invert-cam" -- \
    --setup eye-in-hand --units m --input "$T/eth.csv"
expect "ETH --invert-cam: weak (camera scale)" 0 weak "camera translations are" -- --setup eye-in-hand --units m --invert-cam --input "$T/eth.csv"
expect "ETH --invert-cam --scale fixed: ok" 0 ok "ok" -- --setup eye-in-hand --units m --invert-cam --scale fixed --input "$T/eth.csv"
expect "ETH --invert-cam, eye-to-hand: inconsistent" 3 inconsistent "--setup eye-in-hand" -- \
    --units m --invert-cam --input "$T/eth.csv"

# ---------------------------------------------------------------- synthetic --------
for setup in eye-to-hand eye-in-hand; do
    other=eye-in-hand; [ $setup = eye-in-hand ] && other=eye-to-hand
    for noise in 0 0.001 0.01 0.02; do
        $PY synth --setup $setup --n 20 --noise $noise --seed 5 > "$T/s.csv"
        expect "synthetic $setup noise $noise: ok" 0 ok "ok" -- --setup $setup --input "$T/s.csv"
        expect "synthetic $setup noise $noise, wrong setup: inconsistent" 3 inconsistent \
            "--setup $setup" -- --setup $other --input "$T/s.csv"
    done
    $PY synth --setup $setup --n 20 --noise 0.005 --seed 6 --invert-cam > "$T/s.csv"
    expect "synthetic $setup, camera inverted: inconsistent" 3 inconsistent "--invert-cam" -- \
        --setup $setup --input "$T/s.csv"
    expect "synthetic $setup, camera inverted, --invert-cam: ok" 0 ok "ok" -- \
        --setup $setup --invert-cam --input "$T/s.csv"
    $PY synth --setup $setup --n 20 --noise 0.005 --seed 7 --robot-scale 0.001 > "$T/s.csv"
    expect "synthetic $setup, robot in m: inconsistent" 3 inconsistent "--robot-units m" -- \
        --setup $setup --input "$T/s.csv"
    expect "synthetic $setup, robot in m, --robot-units m: ok" 0 ok "ok" -- \
        --setup $setup --robot-units m --input "$T/s.csv"
done

# weak motion, closed form: 3 degree motions with noise
$PY synth --n 20 --max-angle 0.05 --noise 0.002 --seed 9 > "$T/small.csv"
expect "--method mdq, 3-degree motions: weak" 0 weak "rotate" -- --method mdq --input "$T/small.csv"
ax=$(field "$T/out.json" 'sum(x * x for x in d["suggested_axis"])')
python3 -c "import sys; sys.exit(0 if abs(float('$ax') - 1) < 1e-6 else 1)" 2>/dev/null \
    && pass "--method mdq weak: suggested axis is a unit vector" || fail "suggested axis" "|a|^2 = $ax"
expect "refined, 3-degree motions: weak" 0 weak "rotate" -- --input "$T/small.csv"

# error bars at N = 3
$PY synth --n 3 --noise 0.005 --seed 11 > "$T/n3.csv"
expect "N = 3: weak, no error bars" 0 weak "too few stations for error bars: add at least" -- --input "$T/n3.csv"
[ "$(field "$T/out.json" 'd["sigma_rotation_rad"] is None and d["sigma_translation_mm"] is None')" = True ] \
    && pass "N = 3: sigma_* null" || fail "N = 3 sigma" "$(field "$T/out.json" 'd["sigma_translation_mm"]')"

# ---------------------------------------------------------------- mdqd / mdq-emit --
BOARD=$SRC/examples/sim_board.yaml CAMK=$SRC/examples/sim_camera.yaml
"$SIM" --out "$T/sim2.lcmlog" --truth "$T/truth2.json" --board "$BOARD" --intrinsics "$CAMK" \
    --seed 3 --stations 2 > /dev/null 2>&1
"$MDQD" --lcm-url "file://$T/sim2.lcmlog?speed=0" --config "$SRC/examples/mdqd.yaml" \
    --publish-url "file://$T/out2.lcmlog?mode=w" --result "$T/res2.json" --quiet 2> "$T/mdqd2.err"
rc=$?
[ "$rc" != 0 ] && pass "mdqd with 2 stations exits non-zero ($rc)" || fail "mdqd 2 stations" "exit 0"
st=$(field "$T/res2.json" 'd[0]["status"] + " " + str(d[0]["dual_quaternion"])')
[ "$st" = "too-few None" ] && pass "mdqd --result: too-few, no transform" || fail "mdqd too-few result" "$st"
"$EMIT" --json "$T/out2.lcmlog" > "$T/emit.json" 2> "$T/emit.err"
rc=$?
v=$(field "$T/emit.json" '[(c["status"], c["dual_quaternion"], c["transform"]) for c in d["calibrations"]][0]')
if [ "$rc" = 1 ] && [ "$v" = "('too-few', None, 'T_robot_cam')" ]; then
    pass "mdq-emit --json on a too-few log: null transform, exit 1"
else
    fail "mdq-emit --json too-few" "exit $rc, $v"
fi
"$EMIT" "$T/out2.lcmlog" > "$T/emit.txt" 2>/dev/null
grep -q "no estimate yet (too-few: 2 of 3 samples)" "$T/emit.txt" \
    && pass "mdq-emit text: no estimate yet (too-few: 2 of 3 samples)" \
    || fail "mdq-emit text too-few" "$(cat "$T/emit.txt")"
grep -q "dual quaternion" "$T/emit.txt" && fail "mdq-emit text too-few" "prints a dual quaternion" \
    || pass "mdq-emit text: no dual quaternion for a too-few camera"
"$EMIT" --yaml "$T/out2.lcmlog" > "$T/emit.yaml" 2>/dev/null
grep -q "dual_quaternion: null" "$T/emit.yaml" && pass "mdq-emit --yaml: dual_quaternion null" \
    || fail "mdq-emit yaml too-few" "$(head -20 "$T/emit.yaml")"

# a good session: mdqd --result carries every field mdq-calibrate prints
"$SIM" --out "$T/sim.lcmlog" --truth "$T/truth.json" --board "$BOARD" --intrinsics "$CAMK" \
    --seed 4 > /dev/null 2>&1
"$MDQD" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$SRC/examples/mdqd.yaml" \
    --publish-url "file://$T/out.lcmlog?mode=w" --result "$T/res.json" --quiet 2>/dev/null
"$CAL" --units m --input "$JHU" > "$T/cal.json" 2>/dev/null
missing=$(python3 - "$T/cal.json" "$T/res.json" <<'EOF'
import json, sys
cal = json.load(open(sys.argv[1])); res = json.load(open(sys.argv[2]))
print(" ".join(sorted(k for k in cal if any(k not in r for r in res))))
EOF
)
[ -z "$missing" ] && pass "mdqd --result has every mdq-calibrate field" || fail "mdqd --result fields" "missing: $missing"
for k in 0 1; do
    v=$(field "$T/res.json" "d[$k]['status'] in ('ok', 'weak') and d[$k]['transform'] == 'T_robot_cam' and len(d[$k]['samples_detail']) == d[$k]['samples']")
    [ "$v" = True ] && pass "mdqd --result calibration $k: usable, named, per-sample detail" \
        || fail "mdqd --result calibration $k" "$(field "$T/res.json" "d[$k]['status'] + ': ' + d[$k]['message']")"
done
"$EMIT" --json "$T/out.lcmlog" > "$T/emit_ok.json" 2>/dev/null && \
    [ "$(field "$T/emit_ok.json" 'all(c["transform"] and c["dual_quaternion"] for c in d["calibrations"])')" = True ] \
    && pass "mdq-emit on a good log: every calibration named and usable, exit 0" \
    || fail "mdq-emit good log" "$(head -c 400 "$T/emit_ok.json")"

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
