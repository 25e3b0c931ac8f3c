#!/bin/sh
# mdqd's guidance from a plan: mdq-plan's stations CSV given to mdqd (--plan or
# plan: in the config), replayed simulated logs of the arm visiting some or all of its
# stations, read back with mdq-emit (text, --json, --yaml).
#  1. 5 of 8 stations visited: guidance names a station not visited (6..8) with its pose
#     from the CSV, the sigma after it below the sigma now; the other camera (no plan) keeps
#     "around-current". The channel is configurable: --channel guidance=NAME, read with
#     mdq-emit --guidance-channel NAME (the default channel then has none).
#  2. all 8 visited (plan: in the YAML config, relative path): "plan complete".
#  3. the visit tolerance: station 1 moved 5 mm is not visited at the default 2 mm (it is
#     the next station), and is at plan_tolerance_mm: 10.
#  5. bad plans and --plan specs: a one-line reason, exit 2, no output log.
#  4. a resumed journal brings the visits back, and mdqd publishes the guidance at once.
#   usage: [KEEP=1] test_plan_guidance_plan.sh BIN_DIR EXAMPLES_DIR
set -eu
BIN=$(cd "$1" && pwd); EX=$(cd "$2" && pwd); T=$(mktemp -d)
[ -z "${KEEP:-}" ] || echo "keeping $T"
trap '[ -n "${KEEP:-}" ] || rm -rf "$T"' EXIT
X="150 450 250 0.494170 -0.312541 0.433627 -0.685625"; Y="20 -35 95 0.976296 0.061083 -0.040722 0.203609"
"$BIN/mdq-plan" --setup eye-to-hand --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
    --guess-x "158 445 256 0.487500 -0.304863 0.433537 -0.693865" \
    --guess-y "12 -30 100 0.972698 0.047582 -0.033756 0.224624" \
    --home "714.921 406.053 613.039 -69.3786 -19.8940 -122.0835" --box "560 870 250 560 460 770" \
    --max-tilt 30 --stations 8 --candidates 400 --seed 7 --out-csv "$T/stations.csv" 2> /dev/null
head -n 6 "$T/stations.csv" > "$T/first5.csv"
sim() { # sim STATIONS.csv OUT.lcmlog
    "$BIN/mdq-sim" --stations "$1" --x "$X" --y "$Y" --board "$EX/sim_board.yaml" \
        --intrinsics "$EX/sim_camera.yaml" --seed 3 --stop-s 1.5 --out "$2" --truth "$T/truth.json" 2> /dev/null
}
sim "$T/first5.csv" "$T/sim5.lcmlog"
sim "$T/stations.csv" "$T/sim8.lcmlog"
run() { # run LOG OUT.lcmlog mdqd-options...
    log=$1; out=$2; shift 2
    "$BIN/mdqd" --lcm-url "file://$log?speed=0" --publish-url "file://$out?mode=w" --quiet "$@"
}

# ---- 1. five of eight visited, guidance on a configured channel ----
run "$T/sim5.lcmlog" "$T/out5.lcmlog" --config "$EX/mdqd.yaml" --plan "ca_1:1=$T/stations.csv" \
    --channel guidance=CELL7_GUIDANCE
"$BIN/mdq-emit" --guidance-channel CELL7_GUIDANCE "$T/out5.lcmlog" > "$T/out5.txt"
"$BIN/mdq-emit" --guidance-channel CELL7_GUIDANCE --json "$T/out5.lcmlog" > "$T/out5.json"
"$BIN/mdq-emit" --guidance-channel CELL7_GUIDANCE --yaml "$T/out5.lcmlog" > "$T/out5.yaml"
"$BIN/mdq-emit" --json "$T/out5.lcmlog" > "$T/default5.json"
grep -A1 "^guidance" "$T/out5.txt"

# ---- 2. all eight visited, the plan from the YAML config (relative path) ----
cp "$EX/sim_board.yaml" "$EX/sim_camera.yaml" "$T/"
cp "$T/stations.csv" "$T/plan8.csv"
python3 - "$EX/mdqd.yaml" "$T/mdqd-plan.yaml" plan8.csv <<'PY'
import sys
src, dst, plan = sys.argv[1:]
out = []
for line in open(src):
    out.append(line)
    if line.strip() == "- name: ca_1":
        out.append("    plan: %s\n" % plan)
open(dst, "w").write("".join(out))
PY
grep -q "plan: plan8.csv" "$T/mdqd-plan.yaml"
(cd / && run "$T/sim8.lcmlog" "$T/out8.lcmlog" --config "$T/mdqd-plan.yaml")
"$BIN/mdq-emit" "$T/out8.lcmlog" > "$T/out8.txt"
"$BIN/mdq-emit" --json "$T/out8.lcmlog" > "$T/out8.json"
grep "^guidance ca_1" "$T/out8.txt"

# ---- 3. the visit tolerance: station 1 moved 5 mm along x ----
python3 - "$T/first5.csv" "$T/moved.csv" <<'PY'
import sys
rows = open(sys.argv[1]).read().splitlines()
h = rows[0].split(","); ix = h.index("robot_x")
f = rows[1].split(","); f[ix] = "%.3f" % (float(f[ix]) + 5.0); rows[1] = ",".join(f)
open(sys.argv[2], "w").write("\n".join(rows) + "\n")
PY
run "$T/sim5.lcmlog" "$T/outm.lcmlog" --config "$EX/mdqd.yaml" --plan "ca_1:1=$T/moved.csv"
"$BIN/mdq-emit" --json "$T/outm.lcmlog" > "$T/outm.json"
sed -e '/^plan_tolerance_mm:/d' -e 's/^pairing: settle/plan_tolerance_mm: 10\npairing: settle/' \
    "$T/mdqd-plan.yaml" > "$T/mdqd-tol.yaml"
grep -q "^plan_tolerance_mm: 10" "$T/mdqd-tol.yaml"
cp "$T/moved.csv" "$T/plan8.csv"   # the config's plan: now the moved five
run "$T/sim5.lcmlog" "$T/outt.lcmlog" --config "$T/mdqd-tol.yaml"
"$BIN/mdq-emit" --json "$T/outt.lcmlog" > "$T/outt.json"

python3 - "$T" <<'PY'
import csv, json, math, re, sys
T = sys.argv[1]
st = {int(r["station"]): r for r in csv.DictReader(open(T + "/stations.csv"))}
def g(path, cam):
    return next(x for x in json.load(open(path))["guidance"] if x["camera"] == cam)
# 1.
a = g(T + "/out5.json", "ca_1")
assert a["next_source"] == "plan" and a["plan_stations"] == 8 and a["plan_visited"] == 5, a
assert a["next_station"] in (6, 7, 8) and not a["plan_complete"], a
s = st[a["next_station"]]
want = [float(s["robot_x"]), float(s["robot_y"]), float(s["robot_z"])]
assert max(abs(p - q) for p, q in zip(a["next_translation_mm"], want)) < 1e-6, (a, want)
pend = [float(s["robot_rx_deg"]), float(s["robot_ry_deg"]), float(s["robot_rz_deg"])]
assert max(abs(p - q) for p, q in zip(a["next_pendant_deg"], pend)) < 1e-3, (a, pend)
assert a["next_sigma_rotation_rad"] < a["sigma_rotation_rad"], a
assert a["next_sigma_translation_mm"] < a["sigma_translation_mm"], a
assert abs(math.hypot(*a["rotate_axis"]) - 1) < 1e-9 and 0 < a["rotate_angle_rad"] <= math.pi, a
b = g(T + "/out5.json", "ca_2")
assert b["next_source"] == "around-current" and b["plan_stations"] == 0 and b["next_station"] is None, b
assert json.load(open(T + "/default5.json"))["guidance"] == []   # not on MDQ_GUIDANCE
txt = open(T + "/out5.txt").read()
assert re.search(r"^guidance ca_1 \(group 1\): 5 samples, .*; plan 5 of 8 stations visited\n"
                 r"  next \(plan\): station %d -> " % a["next_station"], txt, re.M), txt
y = open(T + "/out5.yaml").read()
assert re.search(r"^guidance:\n  - camera: \"ca_1\"\n", y, re.M) and "next_station: %d\n" % a["next_station"] in y, y
# 2.
c = g(T + "/out8.json", "ca_1")
assert c["next_source"] == "plan-complete" and c["plan_complete"] and c["plan_visited"] == 8, c
assert c["next_station"] is None and c["next_robot_dq"] is None and c["rotate_axis"] is None, c
assert re.search(r"^guidance ca_1 .*; plan 8 of 8 stations visited; plan complete$",
                 open(T + "/out8.txt").read(), re.M)
# 3.
m = g(T + "/outm.json", "ca_1")
assert m["plan_stations"] == 5 and m["plan_visited"] == 4 and m["next_station"] == 1, m
t = g(T + "/outt.json", "ca_1")
assert t["plan_stations"] == 5 and t["plan_visited"] == 5 and t["plan_complete"], t
print("test_plan_guidance_plan: next station %d of the 3 left (sigma %.4f -> %.4f deg), plan "
      "complete after 8, tolerance 2 mm / 10 mm: ok" % (a["next_station"],
      math.degrees(a["sigma_rotation_rad"]), math.degrees(a["next_sigma_rotation_rad"])))
PY

# ---- 4. a journal resumed: the visits come back with its samples, published at once ----
run "$T/sim5.lcmlog" "$T/outj1.lcmlog" --config "$EX/mdqd.yaml" --plan "ca_1:1=$T/stations.csv" \
    --journal "$T/journal"
: > "$T/nothing.lcmlog"
run "$T/nothing.lcmlog" "$T/outj2.lcmlog" --config "$EX/mdqd.yaml" --plan "ca_1:1=$T/stations.csv" \
    --journal "$T/journal" 2> /dev/null
"$BIN/mdq-emit" --json "$T/outj2.lcmlog" > "$T/outj2.json"
python3 - "$T/outj2.json" "$T/out5.json" <<'PY'
import json, sys
j = next(x for x in json.load(open(sys.argv[1]))["guidance"] if x["camera"] == "ca_1")
a = next(x for x in json.load(open(sys.argv[2]))["guidance"] if x["camera"] == "ca_1")
assert j["plan_visited"] == 5 and j["next_station"] == a["next_station"], (j, a)
assert abs(j["next_sigma_rotation_rad"] / a["next_sigma_rotation_rad"] - 1) < 1e-9, (j, a)
print("journal resumed: plan 5 of 8 visited, next station %d" % j["next_station"])
PY

# ---- 5. refusals ----
printf 'station,robot_x,robot_y,robot_z\n1,1,2,3\n' > "$T/nohead.csv"
printf 'station,robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz\n1,1,2,3,2,0,0,0\n' > "$T/notunit.csv"
printf 'station,robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz\n' > "$T/empty.csv"
refuse() { # refuse WHAT mdqd-options...
    what=$1; shift
    rm -f "$T/bad.lcmlog"
    rc=0
    run "$T/sim5.lcmlog" "$T/bad.lcmlog" --config "$EX/mdqd.yaml" "$@" 2> "$T/err" || rc=$?
    [ "$rc" -eq 2 ] && [ "$(wc -l < "$T/err")" -eq 1 ] && [ ! -s "$T/bad.lcmlog" ] ||
        { echo "FAIL: $what: rc $rc, stderr:"; cat "$T/err"; exit 1; }
    echo "  refused ($what): $(cat "$T/err")"
}
refuse "missing file" --plan "ca_1:1=$T/none.csv"
refuse "no quaternion columns" --plan "ca_1:1=$T/nohead.csv"
refuse "not a unit quaternion" --plan "ca_1:1=$T/notunit.csv"
refuse "no stations" --plan "ca_1:1=$T/empty.csv"
refuse "unknown calibration" --plan "ca_9:1=$T/stations.csv"
refuse "two groups, no target" --plan "$T/stations.csv"
echo "test_plan_guidance_plan: ok"
