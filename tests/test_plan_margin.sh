#!/bin/sh
# test_plan_margin.sh BIN_DIR SRC_DIR - a plan made from guesses 2 deg / 10 mm off the truth
# (a hand-measured guess) keeps the whole board in the image in the real cell only with
# --guess-uncertainty: without it some planned stations lose tags, with "2 10" none do, and
# --json says how many would at that uncertainty (random guesses that far off).
set -eu
BIN=$1 SRC=$2
EX=$SRC/examples
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
TRUE_X="150 450 250 0.494170 -0.312541 0.433627 -0.685625"   # demo-plan's cell (ca_1)
TRUE_Y="20 -35 95 0.976296 0.061083 -0.040722 0.203609"
HOME="714.921 406.053 613.039 -69.3786 -19.8940 -122.0835"
BOX="560 870 250 560 460 770"
# the guesses: the truth moved by exactly 2 deg about an axis and 10 mm along a direction
guess() {
    python3 - "$1" "$2" "$3" <<'PY'
import math, sys
p = [float(v) for v in sys.argv[1].split()]
ax = [float(v) for v in sys.argv[2].split()]; d = [float(v) for v in sys.argv[3].split()]
na = math.sqrt(sum(a * a for a in ax)); nd = math.sqrt(sum(a * a for a in d))
h = math.radians(2) / 2
e = [math.cos(h)] + [math.sin(h) * a / na for a in ax]
q = p[3:]
m = [q[0]*e[0]-q[1]*e[1]-q[2]*e[2]-q[3]*e[3], q[0]*e[1]+q[1]*e[0]+q[2]*e[3]-q[3]*e[2],
     q[0]*e[2]-q[1]*e[3]+q[2]*e[0]+q[3]*e[1], q[0]*e[3]+q[1]*e[2]-q[2]*e[1]+q[3]*e[0]]
t = [p[k] + 10 * d[k] / nd for k in range(3)]
print(" ".join("%.6f" % v for v in t + m))
PY
}
plan() {  # plan NAME GX GY [options...] -> T/NAME.csv, T/NAME.json
    name=$1 gx=$2 gy=$3; shift 3
    "$BIN/mdq-plan" --setup eye-to-hand --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
        --guess-x "$gx" --guess-y "$gy" --home "$HOME" --box "$BOX" --max-tilt 30 --stations 12 \
        --candidates 1500 --seed 7 --out-csv "$T/$name.csv" --json "$T/$name.json" "$@" 2>/dev/null
}
check() { "$BIN/plan_truth_check" eye-to-hand "$EX/sim_board.yaml" "$EX/sim_camera.yaml" "$TRUE_X" "$TRUE_Y" "$T/$1.csv"; }
lost() { check "$1" | sed 's/.* stations, \([0-9]*\) lose.*/\1/'; }
without=0 with=0 stations=0 k=0
for dirs in "1 0 0|0 1 0" "0 1 1|1 0 0" "0 0 1|1 1 0" "1 1 0|0 0 1" "1 -1 1|0 1 -1" "-1 0 1|1 0 1"; do
    k=$((k + 1))
    ax=${dirs%%|*} d=${dirs##*|}
    GX=$(guess "$TRUE_X" "$ax" "$d"); GY=$(guess "$TRUE_Y" "$d" "$ax")
    plan a$k "$GX" "$GY"
    plan b$k "$GX" "$GY" --guess-uncertainty "2 10"
    echo "guesses $k, as given:              $(check a$k)"
    echo "guesses $k, --guess-uncertainty 2 10: $(check b$k)"
    without=$((without + $(lost a$k))); with=$((with + $(lost b$k))); stations=$((stations + 12))
done
echo "planned stations losing tags in the real cell: $without of $stations without, $with with --guess-uncertainty"
fail=0
[ "$without" -gt 0 ] || { echo "FAIL: the rough guesses lost no tags: the test shows nothing"; fail=1; }
[ "$with" -eq 0 ] || { echo "FAIL: stations planned with --guess-uncertainty 2 10 lose tags"; fail=1; }
python3 - "$T/a1.json" "$T/b1.json" <<'PY' || fail=1
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
print("json: as given: uncertainty %g deg %g mm (%s), margin +%.1f px, %d stations would lose tags"
      % (a["guess_uncertainty_deg"], a["guess_uncertainty_mm"], a["guess_uncertainty_source"],
         a["guess_margin_px_max"], a["stations_losing_tags"]))
print("json: 2 10: margin +%.1f px, %d of %d stations would lose tags in %d random guesses that far off (%.2f %%)"
      % (b["guess_margin_px_max"], b["stations_losing_tags"], b["stations"], b["guess_draws"],
         100 * b["tag_loss_fraction"]))
ok = (a["guess_uncertainty_source"] == "none" and a["guess_margin_px_max"] == 0 and
      b["guess_uncertainty_source"] == "given" and abs(b["guess_uncertainty_deg"] - 2) < 1e-9 and
      b["guess_margin_px_max"] > 20 and b["stations_losing_tags"] == 0)
sys.exit(0 if ok else 1)
PY
# from an mdq-calibrate result: 3 sigma of its X
python3 - "$T/r.json" "$TRUE_X" "$TRUE_Y" <<'PY'
import json, sys
def dq(p):
    t, q = p[:3], p[3:]
    d = [-(t[0]*q[1]+t[1]*q[2]+t[2]*q[3]) / 2, (t[0]*q[0]+t[1]*q[3]-t[2]*q[2]) / 2,
         (-t[0]*q[3]+t[1]*q[0]+t[2]*q[1]) / 2, (t[0]*q[2]-t[1]*q[1]+t[2]*q[0]) / 2]
    return q + d
x = [float(v) for v in sys.argv[2].split()]; y = [float(v) for v in sys.argv[3].split()]
json.dump({"dual_quaternion": dq(x), "Y_dual_quaternion": dq(y), "sigma_rotation_rad": 0.001,
           "sigma_translation_mm": 0.5}, open(sys.argv[1], "w"))
PY
"$BIN/mdq-plan" --setup eye-to-hand --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
    --guess-x-json "$T/r.json" --home "$HOME" --box "$BOX" --max-tilt 30 --stations 8 \
    --candidates 500 --seed 7 --json "$T/c.json" 2>/dev/null
python3 - "$T/c.json" <<'PY' || fail=1
import json, math, sys
c = json.load(open(sys.argv[1]))
print("--guess-x-json: %s: %.4f deg, %.2f mm" % (c["guess_uncertainty_source"],
      c["guess_uncertainty_deg"], c["guess_uncertainty_mm"]))
sys.exit(0 if c["guess_uncertainty_source"] == "3 sigma of --guess-x-json" and
         abs(c["guess_uncertainty_deg"] - math.degrees(0.003)) < 1e-6 and
         abs(c["guess_uncertainty_mm"] - 1.5) < 1e-9 else 1)
PY
"$BIN/mdq-plan" --guess-uncertainty "2" --setup eye-to-hand --board "$EX/sim_board.yaml" \
    --intrinsics "$EX/sim_camera.yaml" --guess-x "$TRUE_X" --guess-y "$TRUE_Y" --home "$HOME" \
    --box "$BOX" --max-tilt 30 --stations 8 > "$T/out" 2> "$T/err" && { echo "FAIL: a bad --guess-uncertainty was taken"; fail=1; }
grep -q "guess-uncertainty" "$T/err" || { echo "FAIL: refusal: $(cat "$T/err")"; fail=1; }
[ "$fail" -eq 0 ] && echo "test_plan_margin: ok"
exit $fail
