#!/bin/sh
# The mdq demo (make demo): replay the shipped dual-arm log through the daemon with file://,
# then print both cameras' camera-to-robot dual quaternions with their error against the
# simulator's truth. Builds nothing: run from the repository root after the build.
#   usage: scripts/demo.sh [BUILD_DIR [MDQD_OPTION...]]   (default build; the options are
#          passed on to mdqd, e.g. --method reprojection)
set -eu
BUILD=${1:-build}
[ $# -gt 0 ] && shift
ROOT=$(cd "$(dirname "$0")/.." && pwd)
MDQD="$BUILD/bin/mdqd"
[ -x "$MDQD" ] || { echo "demo: $MDQD not built (run make first)" >&2; exit 2; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
echo "\$ $MDQD --lcm-url 'file://$ROOT/examples/demo.lcmlog?speed=0' --config examples/mdqd.yaml${*:+ $*} --result result.json"
"$MDQD" --lcm-url "file://$ROOT/examples/demo.lcmlog?speed=0" \
        --config "$ROOT/examples/mdqd.yaml" "$@" --result "$OUT/result.json"
python3 - "$OUT/result.json" "$ROOT/examples/demo_truth.json" <<'PY'
import json, math, sys
res = json.load(open(sys.argv[1])); truth = json.load(open(sys.argv[2]))
def qmul(a, b):
    return [a[0]*b[0]-a[1]*b[1]-a[2]*b[2]-a[3]*b[3], a[0]*b[1]+a[1]*b[0]+a[2]*b[3]-a[3]*b[2],
            a[0]*b[2]-a[1]*b[3]+a[2]*b[0]+a[3]*b[1], a[0]*b[3]+a[1]*b[2]-a[2]*b[1]+a[3]*b[0]]
def angle_deg(q, r):
    d = qmul([q[0], -q[1], -q[2], -q[3]], r)
    return math.degrees(2 * math.atan2(math.sqrt(sum(x * x for x in d[1:])), abs(d[0])))
print("sim truth: clock offset %d us (robot = camera + offset)" % truth["clock_offset_us"])
for t in truth["cameras"]:
    r = next((r for r in res if r["camera"] == t["camera"] and r["group"] == t["group"]), None)
    if r is None or r["status"] not in ("ok", "weak"):
        print("%s: NOT CALIBRATED (%s: %s)" % (t["camera"], r and r["status"], r and r["message"]))
        sys.exit(1)
    X = t["T_robot_cam"]
    dt = math.dist(r["translation_mm"], X["translation_mm"])
    da = angle_deg(r["rotation_quaternion"], X["rotation_quaternion"])
    print("%s (group %d, %s, %d station samples): %s, %s dual quaternion [w x y z | w' x' y' z']"
          % (r["camera"], r["group"], r["setup"], r["samples"], r["status"], r["transform"]))
    if r["status"] != "ok":
        print("   " + r["message"])
    print("   " + " ".join("%.6f" % v for v in r["dual_quaternion"]))
    print("   translation %s mm; error vs truth %.3f mm, %.4f deg; clock offset %d us%s"
          % (" ".join("%.2f" % v for v in r["translation_mm"]), dt, da, r["clock_offset_us"],
             " (estimated)" if r.get("clock_offset_estimated") else ""))
    if r.get("sigma_translation_mm") is not None:
        print("   %s estimate, its own error bars: sigma %.3f mm, %.4f deg"
              % (r["method"], r["sigma_translation_mm"], math.degrees(r["sigma_rotation_rad"])))
c = next((r for r in res if r["camera"] == "ca_1"), None)
cc = c and next((x for x in c.get("camera_to_camera", []) if x["to"] == "ca_2"), None)
if cc:
    T = truth["T_ca_1_ca_2"]
    print("ca_1->ca_2 (eq. 1): translation %s mm; error vs truth %.3f mm, %.4f deg"
          % (" ".join("%.2f" % v for v in cc["translation_mm"]),
             math.dist(cc["translation_mm"], T["translation_mm"]),
             angle_deg(cc["rotation_quaternion"], T["rotation_quaternion"])))
PY
