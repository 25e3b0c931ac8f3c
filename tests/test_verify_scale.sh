#!/bin/sh
# test_verify_scale.sh - mdq-verify against a calibration made with --scale estimate
# (calfile.h camera_scale): rendered images of the 40 mm board (tests/test_detect_gen, 20
# stations), detected and verified with a board file that says 40.6 mm (a 98.5 % print);
# 12 stations calibrated with --scale estimate (camera_scale ~0.985), 8 held out:
#   - with its scale every held-out image consistent (exit 0; before: all 8 NOT consistent,
#     rms 5 px);
#   - the same calibration without its scale (scale_mode fixed, camera_scale null) flags
#     all 8 (exit 3): the test can fail.
# usage: test_verify_scale.sh MDQ_VERIFY MDQ_DETECT TEST_DETECT_GEN MDQ_CALIBRATE SRC WORKDIR
set -eu
V=$1 DET=$2 GEN=$3 CAL=$4 SRC=$5 W=$6
EX=$SRC/examples
CAM=$EX/camera_1280x720.yaml
rm -rf "$W" && mkdir -p "$W/img"
fails=0
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

sed 's/^tagSize: 0.04$/tagSize: 0.0406091370558376/' "$EX/board_6x6.yaml" > "$W/nominal.yaml"
grep -q '^tagSize: 0.0406' "$W/nominal.yaml" || { echo "FAIL: board edit"; exit 1; }
"$GEN" "$EX/board_6x6.yaml" "$CAM" "$W/img" 20 11 > /dev/null
head -13 "$W/img/robot.csv" > "$W/r_cal.csv"
{ head -1 "$W/img/robot.csv"; tail -n +14 "$W/img/robot.csv"; } > "$W/r_held.csv"
"$DET" --quiet --intrinsics "$CAM" --board "$W/nominal.yaml" --csv "$W/cam.csv" \
    $(tail -n +2 "$W/r_cal.csv" | cut -d, -f1)
"$SRC/scripts/join-csv" --by stamp_us "$W/r_cal.csv" "$W/cam.csv" -o "$W/pairs.csv"
"$CAL" --scale estimate --input "$W/pairs.csv" > "$W/x.json"
if python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if d['scale_mode'] == 'estimate' and abs(d['camera_scale'] - 0.985) < 1e-3 else 1)" "$W/x.json"
then ok "estimate: camera_scale 0.985"; else bad "estimate: camera_scale"; fi
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); d['scale_mode'], d['camera_scale'] = 'fixed', None; json.dump(d, open(sys.argv[2], 'w'))" "$W/x.json" "$W/x0.json"

verify() { # CALIBRATION: the held-out set; exit code in $rc
    set +e; "$V" --calibration "$1" --intrinsics "$CAM" --board "$W/nominal.yaml" \
        --robot "$W/r_held.csv" --camera-images "$W/img" > "$W/out.txt" 2> "$W/err.txt"; rc=$?; set -e
}
verify "$W/x.json"
if [ "$rc" = 0 ] && grep -q "8 image(s): 8 consistent" "$W/out.txt"; then ok "with its scale: 8 consistent"
else bad "with its scale: exit $rc"; tail -3 "$W/out.txt" "$W/err.txt"; fi
verify "$W/x0.json"
if [ "$rc" = 3 ] && grep -q "8 image(s): 0 consistent, 8 not" "$W/out.txt"; then ok "without its scale: 8 not consistent"
else bad "without its scale: exit $rc"; tail -3 "$W/out.txt" "$W/err.txt"; fi
[ "$fails" = 0 ] && echo "all passed" && exit 0
echo "$fails failed"; exit 1
