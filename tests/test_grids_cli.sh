#!/bin/sh
# Checkerboard, ChArUco and circle-grid boards as a user runs them (board.h POINT GRIDS): rendered stations
# with a known X (test_detect_gen) -> mdq-detect --csv --corners --debug-dir -> join-csv ->
# mdq-calibrate (X within 0.5 mm / 0.05 deg of the truth), and --method reprojection on the
# corners CSV (one row per point, corner 0, ids on the board). Then the refusals: a
# checkerboard cut by the image border (the reason on stderr), a symmetric checkerboard file
# (the fix named), Kalibr's checkerboard file as Kalibr ships it.
# usage: test_grids_cli.sh MDQ_DETECT TEST_DETECT_GEN MDQ_CALIBRATE SRC_DIR WORK_DIR
set -eu
DET=$1 GEN=$2 CAL=$3 SRC=$4 W=$5
K=$SRC/examples/camera_1280x720.yaml
rm -rf "$W" && mkdir -p "$W"
cd "$W"
fail=0
bad() { echo "FAIL: $*"; fail=1; }
for t in checkerboard charuco circlegrid; do
    B=$SRC/examples/board_$t.yaml
    mkdir -p "$t" && "$GEN" "$B" "$K" "$t" 6 3 0.45 0.7 > /dev/null
    "$DET" --quiet --intrinsics "$K" --board "$B" --csv "$t.csv" --corners "$t.corners.csv" \
        --debug-dir "$t.dbg" "$t" 2> "$t.err" || bad "$t: mdq-detect: $(cat "$t.err")"
    [ "$(ls "$t.dbg" | wc -l)" -eq 6 ] || bad "$t: $(ls "$t.dbg" | wc -l) debug images"
    python3 - "$t.csv" "$t.corners.csv" "$t" <<'PY' || bad "$t: CSV"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
cor = list(csv.DictReader(open(sys.argv[2])))
n = {"checkerboard": 42, "charuco": 24, "circlegrid": 44}[sys.argv[3]]
assert len(rows) == 6, len(rows)
assert all(r["cov_00"] and r["cov_55"] and float(r["cov_33"]) > 0 for r in rows)
assert all(c["corner"] == "0" for c in cor), "a point has corner 0 only"
for r in rows:
    ids = [int(c["tag_id"]) for c in cor if c["image"] == r["image"]]
    assert len(ids) == len(set(ids)) == int(r["tags"]), (r["image"], len(ids), r["tags"])
    assert all(0 <= i < n for i in ids)
    if sys.argv[3] != "charuco":
        assert len(ids) == n
print("%s: %d poses, %d corner rows" % (sys.argv[3], len(rows), len(cor)))
PY
    python3 "$SRC/scripts/join-csv" "$t/robot.csv" "$t.csv" --by image -o "$t.pairs.csv"
    "$CAL" --input "$t.pairs.csv" > "$t.x.json" 2> "$t.cal.err" || bad "$t: mdq-calibrate: $(cat "$t.cal.err")"
    "$CAL" --method reprojection --input "$t.pairs.csv" --intrinsics "$K" --board "$B" \
        --corners "$t.corners.csv" > "$t.rep.json" 2> "$t.rep.err" ||
        bad "$t: mdq-calibrate --method reprojection: $(cat "$t.rep.err")"
    python3 - "$t.x.json" "$t.rep.json" "$t/truth.txt" "$t" <<'PY' || bad "$t: X not within 0.5 mm / 0.05 deg"
import json, math, sys
t = [float(v) for v in open(sys.argv[3]).read().split()]
ok = True
for name, path in (("refined", sys.argv[1]), ("reprojection", sys.argv[2])):
    r = json.load(open(path))
    q, p = r["rotation_quaternion"], r["translation_mm"]
    ang = 2 * math.degrees(math.acos(min(1.0, abs(sum(a * b for a, b in zip(q, t[:4]))))))
    dt = math.dist(p, t[4:])
    print(f"{sys.argv[4]} {name}: X error {dt:.4f} mm, {ang:.5f} deg over {r['samples']} stations")
    ok = ok and dt <= 0.5 and ang <= 0.05
sys.exit(0 if ok else 1)
PY
done

# A checkerboard cut by the border: no pose, and the reason says the board must be whole.
mkdir -p near && "$GEN" "$SRC/examples/board_checkerboard.yaml" "$K" near 3 4 0.18 0.2 > /dev/null
if "$DET" --intrinsics "$K" --board "$SRC/examples/board_checkerboard.yaml" near 2> near.err; then
    bad "a checkerboard larger than the view gave a pose"
fi
grep -q "must be seen whole\|must be in view" near.err || bad "partial checkerboard: $(cat near.err)"

# A symmetric checkerboard: refused before any image, naming the fix.
printf 'target_type: checkerboard\ntargetCols: 7\ntargetRows: 5\nrowSpacingMeters: 0.03\ncolSpacingMeters: 0.03\n' > sym.yaml
if "$DET" --intrinsics "$K" --board sym.yaml checkerboard 2> sym.err; then bad "symmetric board accepted"; fi
grep -q "even x odd square count" sym.err || bad "symmetric board: $(cat sym.err)"
[ "$fail" = 0 ] && echo "test_grids_cli: ok"
exit $fail
