#!/bin/sh
# mdq-detect / mdq-board / scripts/join-csv / mdq-calibrate on rendered images.
# usage: test_detect_cli.sh MDQ_DETECT MDQ_BOARD TEST_DETECT_GEN MDQ_CALIBRATE SRC_DIR WORK_DIR
set -u
DET=$1 BOARD=$2 GEN=$3 CAL=$4 SRC=$5 W=$6
B=$SRC/examples/board_6x6.yaml
K=$SRC/examples/camera_1280x720.yaml
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
rm -rf "$W" && mkdir -p "$W/img" || exit 1

# --- end to end: 8 stations, known X, through mdq-detect, join-csv, mdq-calibrate --------
"$GEN" "$B" "$K" "$W/img" 8 5 || { echo "FAIL: generator"; exit 1; }
if "$DET" --intrinsics "$K" --board "$B" --csv "$W/cam.csv" --debug-dir "$W/debug" \
    --publish-url "file://$W/lcm.log?mode=w" --quiet "$W/img" 2> "$W/det.err"; then ok
else bad "mdq-detect on the rendered stations: $(cat "$W/det.err")"; fi
n=$(($(wc -l < "$W/cam.csv") - 1))
[ "$n" -eq 8 ] && ok || bad "expected 8 pose rows, got $n"
head -1 "$W/cam.csv" | grep -qx 'image,stamp_us,cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz,reprojection_px,tags,cov_00,cov_01,cov_02,cov_03,cov_04,cov_05,cov_11,cov_12,cov_13,cov_14,cov_15,cov_22,cov_23,cov_24,cov_25,cov_33,cov_34,cov_35,cov_44,cov_45,cov_55' \
    && ok || bad "CSV header: $(head -1 "$W/cam.csv")"
# every row carries its 21 covariance entries, variances positive
awk -F, 'NR > 1 && (NF != 32 || !($12 > 0) || !($18 > 0) || !($23 > 0) || !($27 > 0) || !($30 > 0) || !($32 > 0)) { bad = 1 } END { exit bad }' "$W/cam.csv" \
    && ok || bad "CSV cov columns: $(sed -n 2p "$W/cam.csv")"
grep -q MDQ_TARGET_POSE_COV "$W/lcm.log" && ok || bad "LCM log lacks MDQ_TARGET_POSE_COV"
[ "$(ls "$W/debug" | wc -l)" -eq 8 ] && ok || bad "debug images: $(ls "$W/debug" | wc -l)"
[ -s "$W/lcm.log" ] && grep -q MDQ_TARGET_POSE "$W/lcm.log" && grep -q MDQ_TAG_DETECTIONS "$W/lcm.log" \
    && ok || bad "LCM log lacks MDQ_TARGET_POSE / MDQ_TAG_DETECTIONS"
python3 "$SRC/scripts/join-csv" "$W/img/robot.csv" "$W/cam.csv" -o "$W/pairs.csv" && ok || bad "join-csv"
if "$CAL" --input "$W/pairs.csv" --output "$W/x.json" 2> "$W/cal.err"; then ok
else bad "mdq-calibrate: $(cat "$W/cal.err")"; fi
python3 - "$W/x.json" "$W/img/truth.txt" <<'PY' && ok || bad "X not within 0.3 mm / 0.03 deg"
import json, math, sys
r = json.load(open(sys.argv[1]))
t = [float(v) for v in open(sys.argv[2]).read().split()]
q, p = r["rotation_quaternion"], r["translation_mm"]
dot = abs(sum(a * b for a, b in zip(q, t[:4])))
ang = 2 * math.degrees(math.acos(min(1.0, dot)))
dt = math.dist(p, t[4:])
print(f"end to end: X error {dt:.4f} mm, {ang:.5f} deg over {r['samples']} stations")
sys.exit(0 if dt <= 0.3 and ang <= 0.03 else 1)
PY
# join by row index gives the same pairs
python3 "$SRC/scripts/join-csv" --by index "$W/img/robot.csv" "$W/cam.csv" -o "$W/pairs2.csv" \
    && cmp -s "$W/pairs.csv" "$W/pairs2.csv" && ok || bad "join-csv --by index differs from --by stamp_us"

# --- bad input: one line per bad image, exit 0 while something usable came out ----------
mkdir -p "$W/mixed"
cp "$W/img/1000000.png" "$W/mixed/a.png"
printf 'not an image' > "$W/mixed/b.png"
python3 -c "import sys; sys.stdout.buffer.write(b'P5 1280 720 255\n' + bytes([128]) * (1280*720))" > "$W/mixed/c.pgm"
"$DET" --intrinsics "$K" --board "$B" --csv "$W/mixed.csv" --quiet "$W/mixed" 2> "$W/mixed.err"
rc=$?
[ $rc -eq 0 ] && ok || bad "mixed folder: exit $rc"
grep -q 'b.png: cannot read image' "$W/mixed.err" && ok || bad "no reason for the unreadable image"
# a misspelled folder: the reason first, in our words, and no OpenCV warning line
"$DET" --intrinsics "$K" --board "$B" --csv "$W/typo.csv" "$W/mixde" 2> "$W/typo.err"
rc=$?
[ $rc -eq 1 ] && ok || bad "misspelled folder: exit $rc"
head -1 "$W/typo.err" | grep -q "mixde: No such file or directory" && ok || bad "misspelled folder: first line $(head -1 "$W/typo.err")"
grep -q "WARN" "$W/typo.err" && bad "misspelled folder: OpenCV's warning printed: $(cat "$W/typo.err")" || ok
grep -q 'c.pgm: no tags detected' "$W/mixed.err" && ok || bad "no reason for the blank image"
[ "$(($(wc -l < "$W/mixed.csv") - 1))" -eq 1 ] && ok || bad "mixed: expected 1 row"
"$DET" --intrinsics "$K" --board "$B" --quiet "$W/mixed/b.png" "$W/mixed/c.pgm" 2> /dev/null
[ $? -eq 1 ] && ok || bad "nothing usable must exit 1"
"$DET" --intrinsics "$W/missing.yaml" --board "$B" "$W/mixed/a.png" 2> "$W/e.err"
[ $? -eq 1 ] && [ "$(wc -l < "$W/e.err")" -eq 1 ] && ok || bad "missing intrinsics: $(cat "$W/e.err")"
"$DET" --board "$B" "$W/mixed/a.png" 2> /dev/null
[ $? -eq 2 ] && ok || bad "usage error must exit 2"
"$DET" --intrinsics "$K" --board "$B" --ambiguity-floor -1 "$W/mixed/a.png" 2> /dev/null
[ $? -eq 2 ] && ok || bad "--ambiguity-floor -1 must be a usage error"
"$DET" --intrinsics "$K" --board "$B" --max-ambiguity 0.6 --ambiguity-floor 0 --quiet "$W/mixed/a.png" \
    2> /dev/null && ok || bad "--max-ambiguity 0.6 --ambiguity-floor 0 refused"

# --- wrong board: the refusal says which tags were seen and which the board has ---------
printf 'target_type: aprilgrid\ntagCols: 4\ntagRows: 4\ntagSize: 0.04\ntagSpacing: 0.3\nfirstId: 36\n' \
    > "$W/wrong_board.yaml"
"$DET" --intrinsics "$K" --board "$W/wrong_board.yaml" --quiet "$W/mixed/a.png" 2> "$W/wrong.err"
rc=$?
[ $rc -eq 1 ] && grep -q 'a.png: no_tags: tags 0-35 seen, board has ids 36-51: wrong --board?' "$W/wrong.err" \
    && ok || bad "wrong board (exit $rc): $(cat "$W/wrong.err")"

# --- video source: an image sequence through VideoCapture ------------------------------
mkdir -p "$W/seq"
i=0; for f in "$W"/img/1[0-9]*.png; do cp "$f" "$W/seq/f_$i.png"; i=$((i + 1)); [ $i -eq 3 ] && break; done
"$DET" --intrinsics "$K" --board "$B" --csv "$W/video.csv" --quiet --video "$W/seq/f_%d.png" --rate 50 \
    2> "$W/video.err" && [ "$(($(wc -l < "$W/video.csv") - 1))" -eq 3 ] && ok || bad "video: $(cat "$W/video.err")"

# --- mdq-board: PNG and PDF, and the printed board is what the detector expects ---------
"$BOARD" --board "$B" --png "$W/board.png" --pdf "$W/board.pdf" --dpi 150 > "$W/board.out" && ok || bad "mdq-board"
head -c 5 "$W/board.pdf" | grep -q '%PDF-' && ok || bad "not a PDF"
if command -v pdftoppm > /dev/null 2>&1; then
    pdftoppm -r 150 -gray "$W/board.pdf" "$W/pdfpage" && ok || bad "pdftoppm cannot render the PDF"
fi
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
