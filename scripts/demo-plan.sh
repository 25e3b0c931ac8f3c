#!/bin/sh
# make demo-plan: plan the stations from rough guesses, write the FS100 job, run the
# simulated cell through the job (mdq-sim --job), calibrate with mdqd, print X vs the truth.
# The cell is mdq-sim's arm 1 (camera ca_1 eye-to-hand, board on the flange); the guesses are
# the true X, Y off by ~10 mm and 1.5 / 3 deg, as a first rough calibration would be.
#   usage: scripts/demo-plan.sh [BUILD_DIR] [STATIONS] [WORK_DIR]   (defaults build, 8, a temp dir)
set -eu
BUILD=${1:-build}; N=${2:-8}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN="$BUILD/bin"
for p in mdq-plan mdq-sim mdqd; do
    [ -x "$BIN/$p" ] || { echo "demo-plan: $BIN/$p not built (run make first)" >&2; exit 2; }
done
if [ -n "${3:-}" ]; then OUT=$3; mkdir -p "$OUT"; else OUT=$(mktemp -d); trap 'rm -rf "$OUT"' EXIT; fi
EX="$ROOT/examples"
TRUE_X="150 450 250 0.494170 -0.312541 0.433627 -0.685625"     # T_robot_cam of ca_1, mm
TRUE_Y="20 -35 95 0.976296 0.061083 -0.040722 0.203609"        # T_ee_target, mm
GUESS_X="158 445 256 0.487500 -0.304863 0.433537 -0.693865"
GUESS_Y="12 -30 100 0.972698 0.047582 -0.033756 0.224624"
HOME="714.921 406.053 613.039 -69.3786 -19.8940 -122.0835"     # the board 750 mm ahead of ca_1
BOX="560 870 250 560 460 770"
"$BIN/mdq-plan" --setup eye-to-hand --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
    --guess-x "$GUESS_X" --guess-y "$GUESS_Y" --home "$HOME" --box "$BOX" --max-tilt 30 \
    --stations "$N" --candidates 1500 --seed 7 --out-csv "$OUT/stations.csv" \
    --out-job "$OUT/CALIB.JBI" --job-name CALIB --speed 10 --settle-ms 1500 --json "$OUT/plan.json"
"$BIN/mdq-sim" --job "$OUT/CALIB.JBI" --x "$TRUE_X" --y "$TRUE_Y" --board "$EX/sim_board.yaml" \
    --intrinsics "$EX/sim_camera.yaml" --seed 3 --stop-s 1.5 --out "$OUT/sim.lcmlog" --truth "$OUT/truth.json"
"$BIN/mdqd" --lcm-url "file://$OUT/sim.lcmlog?speed=0" --config "$EX/mdqd.yaml" --result "$OUT/result.json" --quiet
python3 - "$OUT/result.json" "$OUT/truth.json" "$OUT/plan.json" <<'PY'
import json, math, sys
res = json.load(open(sys.argv[1])); truth = json.load(open(sys.argv[2])); plan = json.load(open(sys.argv[3]))
t = next(c for c in truth["cameras"] if c["camera"] == "ca_1")
r = next((r for r in res if r["camera"] == "ca_1"), None)
if r is None or r["status"] not in ("ok", "weak"):
    print("ca_1: NOT CALIBRATED (%s)" % (r and r["message"])); sys.exit(1)
X = t["T_robot_cam"]
d = sum(a * b for a, b in zip(r["rotation_quaternion"], X["rotation_quaternion"]))
e_deg = math.degrees(2 * math.acos(min(1.0, abs(d))))
e_mm = math.dist(r["translation_mm"], X["translation_mm"])
print("plan: %d stations, predicted sigma %.4f deg, %.3f mm (random feasible: %.4f deg, %.3f mm)"
      % (plan["stations"], math.degrees(plan["predicted_sigma_rotation_rad"]),
         plan["predicted_sigma_translation_mm"], math.degrees(plan["random_sigma_rotation_rad"]),
         plan["random_sigma_translation_mm"]))
print("ca_1 from the planned job: %s, %d samples, translation %s mm"
      % (r["status"], r["samples"], " ".join("%.2f" % v for v in r["translation_mm"])))
print("   error vs truth %.3f mm, %.4f deg" % (e_mm, e_deg))
if r.get("sigma_translation_mm") is not None:
    print("   mdqd's own error bars: sigma %.3f mm, %.4f deg"
          % (r["sigma_translation_mm"], math.degrees(r["sigma_rotation_rad"])))
sys.exit(0 if e_mm < 2.0 and e_deg < 0.2 else 1)
PY
