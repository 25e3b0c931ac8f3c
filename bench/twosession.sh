#!/bin/sh
# twosession.sh - a hand-eye cell calibrated twice: the two sessions' X against each other
# in units of their sigma (docs/vision.md "Two sessions").
#
# usage: bench/twosession.sh BIN [DATASET [WORK]]
#        bench/twosession.sh BIN --rendered [WORK]
#   BIN      the build's bin/ (mdq-detect, mdq-calibrate, bench_detect, test_detect_gen)
#   DATASET  a folder with board.yaml (mdq board YAML, e.g. target_type checkerboard),
#            camera.yaml (mdq intrinsics YAML) and one sub-folder per session holding the
#            photos and robot.csv (image,stamp_us,robot_x,robot_y,robot_z,robot_qw,robot_qx,
#            robot_qy,robot_qz: mm, the flange in the robot base, one row per photo; image
#            as mdq-detect names it: SESSION/FILE). The photos stay where they are: nothing
#            of the dataset is copied into the repository. Without it (or empty) the
#            folder named by MDQ_TWOSESSION_DATA, which is how `make bench` passes it.
#   --rendered  two sessions rendered here instead (test_detect_gen: a checkerboard of
#            11 x 8 inner corners of 20.2 mm, 21 and 19 stations, one true X), to check the
#            script and the sigmas where the truth is known.
# Per session: photos with a full board detected (of all photos), mdq-detect's poses
# against cv::solvePnP on the same corners (bench_detect --pnp-check, 0.05 px), X and its
# sigma from the pose level (mdq-calibrate) and from --method reprojection (the corners),
# the camera scale (--scale check: s, its sigma, how far X would move, the check's status;
# --scale estimate: X with s free) and diagnosis.scale; then the two sessions' difference in sigma units (rotation angle / sqrt(s1^2 + s2^2),
# translation distance likewise). Exits 0 when DATASET is absent (a line says so).
set -eu
BIN=$(cd "$1" && pwd) DS=${2:-${MDQ_TWOSESSION_DATA:-}} W=${3:-${TMPDIR:-/tmp}/mdq_twosession}
SRC=$(cd "$(dirname "$0")/.." && pwd)
SETUP=${SETUP:-eye-in-hand}
if [ -z "$DS" ]; then
    echo "twosession: skipped: no dataset given (set MDQ_TWOSESSION_DATA to a folder with board.yaml, camera.yaml and a folder per session with robot.csv; see bench/twosession.sh)"
    exit 0
fi
if [ "$DS" != "--rendered" ] && { [ ! -f "$DS/board.yaml" ] || [ ! -f "$DS/camera.yaml" ]; }; then
    echo "twosession: skipped: no dataset at $DS (want board.yaml, camera.yaml and a folder per session with robot.csv; see bench/twosession.sh)"
    exit 0
fi
rm -rf "$W" && mkdir -p "$W"
if [ "$DS" = "--rendered" ]; then
    DS=$W/rendered && mkdir -p "$DS"
    printf 'target_type: checkerboard\ntargetCols: 11\ntargetRows: 8\nrowSpacingMeters: 0.0202\ncolSpacingMeters: 0.0202\n' \
        > "$DS/board.yaml"
    cp "$SRC/examples/camera_1280x720.yaml" "$DS/camera.yaml"
    (cd "$DS" && mkdir -p s1 s2 && "$BIN/test_detect_gen" board.yaml camera.yaml s1 21 1 0.35 0.6 > /dev/null &&
        "$BIN/test_detect_gen" board.yaml camera.yaml s2 19 2 0.35 0.6 > /dev/null)
    SETUP=eye-to-hand   # test_detect_gen's cell
fi
B=$DS/board.yaml K=$DS/camera.yaml
sessions=$(cd "$DS" && for d in */; do [ -f "$d/robot.csv" ] && echo "${d%/}"; done)
[ -n "$sessions" ] || { echo "twosession: no session folder with robot.csv in $DS"; exit 1; }
for s in $sessions; do
    n=$(ls "$DS/$s" | grep -ci '\.\(png\|jpg\|jpeg\)$' || true)
    (cd "$DS" && "$BIN/mdq-detect" --quiet --intrinsics "$K" --board "$B" --csv "$W/$s.csv" \
        --corners "$W/$s.corners.csv" "$s" 2> "$W/$s.det.err") || true
    got=$(($(wc -l < "$W/$s.csv" 2>/dev/null || echo 1) - 1))
    echo "$s: $got of $n photos with a pose (full board)"
    [ -s "$W/$s.det.err" ] && sed 's/^/  mdq-detect: /' "$W/$s.det.err" | sort | uniq -c | head -5
    [ "$got" -ge 3 ] || { echo "$s: too few poses to go on"; continue; }
    "$BIN/bench_detect" --pnp-check "$K" "$B" "$W/$s.csv" "$W/$s.corners.csv" 0.05 | tail -1 |
        sed "s/^/$s: /" || true
    python3 "$SRC/scripts/join-csv" "$DS/$s/robot.csv" "$W/$s.csv" --by image -o "$W/$s.pairs.csv"
    "$BIN/mdq-calibrate" --setup "$SETUP" --input "$W/$s.pairs.csv" > "$W/$s.pose.json" \
        2> "$W/$s.pose.err" || sed "s/^/$s: mdq-calibrate: /" "$W/$s.pose.err"
    "$BIN/mdq-calibrate" --setup "$SETUP" --scale estimate --input "$W/$s.pairs.csv" > "$W/$s.est.json" \
        2> "$W/$s.est.err" || sed "s/^/$s: mdq-calibrate --scale estimate: /" "$W/$s.est.err"
    "$BIN/mdq-calibrate" --setup "$SETUP" --method reprojection --input "$W/$s.pairs.csv" \
        --intrinsics "$K" --board "$B" --corners "$W/$s.corners.csv" > "$W/$s.rep.json" \
        2> "$W/$s.rep.err" || sed "s/^/$s: mdq-calibrate --method reprojection: /" "$W/$s.rep.err"
done
python3 - "$W" "$DS" $sessions <<'PY'
import json, math, os, sys
w, ds, ss = sys.argv[1], sys.argv[2], sys.argv[3:]
def load(p):
    try:
        return json.load(open(p))
    except (OSError, ValueError):
        return None
truth = None
tf = [os.path.join(ds, s, "truth.txt") for s in ss]
if all(os.path.exists(f) for f in tf):
    truth = [float(v) for v in open(tf[0]).read().split()]
def ang(qa, qb):
    return 2 * math.degrees(math.acos(min(1.0, abs(sum(a * b for a, b in zip(qa, qb))))))
for s in ss:
    r = load(os.path.join(w, f"{s}.pose.json"))
    if r and r.get("camera_scale") is not None:
        cs, sg = r["camera_scale"], r["camera_scale_sigma"]
        dg = (r.get("diagnosis") or {}).get("scale")
        dgs = "none" if dg is None else f"{dg:.4f}"
        print(f"{s} camera scale: s = {cs:.5f} +- {sg:.5f} ({abs(cs - 1) / sg:.1f} sigma), "
              f"X would move {r.get('scale_shift_mm', 0):.2f} mm, --scale check: status {r['status']}, "
              f"diagnosis.scale {dgs}")
names = {"pose": "pose level", "est": "--scale estimate", "rep": "--method reprojection"}
for kind in ("pose", "est", "rep"):
    name = names[kind]
    rs = [(s, load(os.path.join(w, f"{s}.{kind}.json"))) for s in ss]
    rs = [(s, r) for s, r in rs if r and r.get("rotation_quaternion")]
    for s, r in rs:
        t, sr, st = r["translation_mm"], math.degrees(r["sigma_rotation_rad"]), r["sigma_translation_mm"]
        extra = ""
        if truth:
            extra = ", truth off %.4f mm %.5f deg" % (math.dist(t, truth[4:]), ang(r["rotation_quaternion"], truth[:4]))
        print(f"{s} {name}: X t = ({t[0]:.3f}, {t[1]:.3f}, {t[2]:.3f}) mm, sigma {st:.3f} mm "
              f"{sr:.4f} deg, {r['samples']} stations, status {r['status']}{extra}")
    if len(rs) >= 2:
        (a, ra), (b, rb) = rs[0], rs[1]
        dr = ang(ra["rotation_quaternion"], rb["rotation_quaternion"])
        dt = math.dist(ra["translation_mm"], rb["translation_mm"])
        sr = math.hypot(math.degrees(ra["sigma_rotation_rad"]), math.degrees(rb["sigma_rotation_rad"]))
        st = math.hypot(ra["sigma_translation_mm"], rb["sigma_translation_mm"])
        print(f"{a} - {b} {name}: {dt:.3f} mm = {dt / st:.2f} sigma, {dr:.4f} deg = {dr / sr:.2f} sigma")
PY
