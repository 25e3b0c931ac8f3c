#!/bin/sh
# End to end: mdq-board's paper sheets (sizes, notes, refusals that leave nothing
# behind), and Kalibr boards through mdq-detect: images rendered from Kalibr's own drawing
# (test_board_kalibr DIR) and mdq-board's printed sheet, poses in Kalibr's target frame.
# usage: test_board_cli.sh MDQ-BOARD MDQ-DETECT TEST_BOARD_KALIBR SRC WORKDIR MDQD
BOARD=$1 DET=$2 KGEN=$3 SRC=$4 W=$5 MDQD=$6
EX=$SRC/examples
rm -rf "$W" && mkdir -p "$W/img" "$W/out" || exit 1
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
lines() { wc -l < "$1" | tr -d ' '; }
empty_dir() { [ -z "$(ls -A "$W/out")" ]; }
has_text() { # PDF text contains $2 (pdftotext when installed, else the raw content stream)
    if command -v pdftotext > /dev/null 2>&1; then
        pdftotext -layout "$1" - | tr -s ' ' | grep -qF -- "$2"
    else
        grep -aqF -- "$2" "$1"
    fi
}

# --- sheets: sizes, orientation, what is printed on them ---------------------------------
"$BOARD" --board "$EX/board_a4.yaml" --paper a4 --png "$W/a4.png" --pdf "$W/a4.pdf" --dpi 100 \
    > "$W/a4.out" 2> "$W/a4.err" && ok || bad "board_a4 on a4: $(cat "$W/a4.err")"
grep -q '^a4 (210.0 x 297.0 mm, portrait)' "$W/a4.out" && ok || bad "a4 line: $(cat "$W/a4.out")"
grep -aq '/MediaBox \[0 0 595.2756 841.8898\]' "$W/a4.pdf" && ok || bad "a4 MediaBox"
python3 -c "
import struct, sys
d = open('$W/a4.png', 'rb').read()
w, h = struct.unpack('>II', d[16:24])
i = d.index(b'pHYs'); ppm = struct.unpack('>I', d[i + 4:i + 8])[0]
sys.exit(0 if (w, h) == (827, 1169) and abs(ppm - 100 / 0.0254) < 1 else 1)" \
    && ok || bad "a4 PNG is not 827x1169 px at 100 dpi"
for t in 'PRINT AT 100 %' '100 mm' 'mdq A4 board: layout mdq, tag36h11, 4 x 5 tags, first id 0, last id 19' \
         'tag size 30.00 mm (black square edge), spacing 0.3 (gap 9.00 mm), pitch 39.00 mm' \
         "origin: top-left corner of tag 0's black square; x right, y down, z into the board"; do
    has_text "$W/a4.pdf" "$t" && ok || bad "a4 PDF lacks '$t'"
done
"$BOARD" --board "$EX/board_a4.yaml" --paper auto --pdf "$W/auto4.pdf" > "$W/auto4.out" \
    && grep -q '^letter (215.9 x 279.4 mm, portrait)' "$W/auto4.out" && ok \
    || bad "auto for board_a4 is not letter: $(cat "$W/auto4.out")"
"$BOARD" --board "$EX/board_a3.yaml" --paper auto --pdf "$W/auto3.pdf" > "$W/auto3.out" \
    && grep -q '^a3 (297.0 x 420.0 mm, portrait)' "$W/auto3.out" && ok \
    || bad "auto for board_a3 is not a3: $(cat "$W/auto3.out")"
"$BOARD" --board "$EX/board_kalibr_a4.yaml" --paper a4 --pdf "$W/k.pdf" > "$W/k.out" && ok || bad "kalibr a4"
for t in 'Kalibr aprilgrid A4: layout kalibr, tag36h11, 4 x 5 tags, first id 0, last id 19' \
         'black border 2 cells' "origin (Kalibr's target frame): bottom-left corner of tag 0's black square; x right, y up"; do
    has_text "$W/k.pdf" "$t" && ok || bad "kalibr PDF lacks '$t'"
done
# A wide board goes landscape.
printf 'target_type: aprilgrid\ntagCols: 6\ntagRows: 3\ntagSize: 0.03\ntagSpacing: 0.3\n' > "$W/wide.yaml"
"$BOARD" --board "$W/wide.yaml" --paper a4 --pdf "$W/wide.pdf" > "$W/wide.out" \
    && grep -q '^a4 (297.0 x 210.0 mm, landscape)' "$W/wide.out" && ok || bad "wide board: $(cat "$W/wide.out")"
# Without --paper: the board alone, as before.
"$BOARD" --board "$EX/board_6x6.yaml" --png "$W/plain.png" > "$W/plain.out" \
    && grep -q '^paper 330.0 x 330.0 mm; mdq layout' "$W/plain.out" && ok || bad "no --paper: $(cat "$W/plain.out")"

# --- refusals: one line, non-zero, nothing written -------------------------------------
refuse() { # refuse CODE WHAT EXPECTED-TEXT ARGS...
    code=$1 what=$2 want=$3; shift 3
    "$BOARD" "$@" > "$W/r.out" 2> "$W/r.err"; rc=$?
    if [ $rc -eq "$code" ] && [ "$(lines "$W/r.err")" -eq 1 ] && grep -qF -- "$want" "$W/r.err" && empty_dir; then ok
    else bad "$what: exit $rc, $(cat "$W/r.err"), out/: $(ls "$W/out")"; fi
}
refuse 1 "A3 board on a4" "does not fit a4 (210.0 x 297.0 mm); use --paper a3" \
    --board "$EX/board_a3.yaml" --paper a4 --png "$W/out/x.png" --pdf "$W/out/x.pdf"
refuse 1 "300 mm board on a3" "does not fit a3 (297.0 x 420.0 mm); it fits none of letter, a4, tabloid, a3" \
    --board "$EX/board_6x6.yaml" --paper a3 --png "$W/out/x.png" --pdf "$W/out/x.pdf"
refuse 1 "300 mm board on auto" "it fits none of letter, a4, tabloid, a3" \
    --board "$EX/board_6x6.yaml" --paper auto --png "$W/out/x.png" --pdf "$W/out/x.pdf"
refuse 2 "unknown paper" "--paper must be letter, a4, tabloid, a3 or auto, not 'a5'" \
    --board "$EX/board_a4.yaml" --paper a5 --pdf "$W/out/x.pdf"
printf 'target_type: aprilgrid\ntagCols: 4\ntagRows: 5\ntagSize: 0.03\ntagSpacing: 0.3\nlayout: kalibre\n' > "$W/badlayout.yaml"
refuse 1 "bad layout" "layout must be mdq or kalibr, not 'kalibre'" \
    --board "$W/badlayout.yaml" --paper a4 --png "$W/out/x.png" --pdf "$W/out/x.pdf"
refuse 1 "unwritable PDF" "cannot write" \
    --board "$EX/board_a4.yaml" --paper a4 --png "$W/out/x.png" --pdf "$W/nodir/x.pdf"

# --- Kalibr boards through mdq-detect -----------------------------------------------------
K=$W/K.yaml
cat > "$K" << 'EOF'
%YAML:1.0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1000., 0., 639.5, 0., 1000., 479.5, 0., 0., 1. ]
image_width: 1280
image_height: 960
EOF
"$KGEN" "$W/img" > "$W/kgen.out" 2>&1 && ok || bad "test_board_kalibr: $(tail -3 "$W/kgen.out")"
cmp_truth() { # cmp_truth CSV: every truth image has a pose within 0.1 mm and 0.05 deg
    python3 - "$1" "$W/img/truth.csv" << 'EOF'
import csv, math, os, sys
cam = {os.path.basename(r['image']): r for r in csv.DictReader(open(sys.argv[1]))}
worst_t = worst_r = 0.0
for t in csv.DictReader(open(sys.argv[2])):
    c = cam.get(t['image'])
    if c is None:
        sys.exit('no pose for ' + t['image'])
    worst_t = max(worst_t, math.dist([float(c['cam_' + k]) for k in 'xyz'],
                                     [float(t[k + '_mm']) for k in 'xyz']))
    d = abs(sum(float(c['cam_q' + k]) * float(t['q' + k]) for k in 'wxyz'))
    worst_r = max(worst_r, 2 * math.degrees(math.acos(min(1.0, d))))
print('worst %.4f mm %.4f deg' % (worst_t, worst_r))
sys.exit(0 if worst_t < 0.1 and worst_r < 0.05 else 1)
EOF
}
"$DET" --quiet --intrinsics "$K" --board "$EX/board_kalibr_a4.yaml" --csv "$W/kal.csv" "$W"/img/kalibr_*.png \
    2> "$W/kal.err" && cmp_truth "$W/kal.csv" > "$W/kal.cmp" && ok \
    || bad "mdq-detect on Kalibr's drawing: $(cat "$W/kal.err" "$W/kal.cmp")"
# A Kalibr target file exactly as Kalibr writes it, through the kalibr: prefix.
printf "target_type: 'aprilgrid' #gridtype\ntagCols: 4\ntagRows: 5\ntagSize: 0.028\ntagSpacing: 0.3\n" > "$W/april.yaml"
"$DET" --quiet --intrinsics "$K" --board "kalibr:$W/april.yaml" --csv "$W/kal2.csv" "$W"/img/kalibr_*.png \
    2> "$W/kal2.err" && cmp_truth "$W/kal2.csv" > /dev/null && ok || bad "kalibr:FILE: $(cat "$W/kal2.err")"
# The same file without the prefix is an mdq-layout board: the 2-cell tags are not seen.
"$DET" --intrinsics "$K" --board "$W/april.yaml" --csv "$W/kal3.csv" "$W"/img/kalibr_0.png 2> "$W/kal3.err"
[ $? -eq 1 ] && grep -q 'no tags detected' "$W/kal3.err" && ok || bad "mdq layout on a Kalibr image: $(cat "$W/kal3.err")"

# mdqd's config takes the same "kalibr:FILE" board, relative to the config's directory.
mkdir -p "$W/mdqd" && cp "$W/april.yaml" "$K" "$W/mdqd/" && : > "$W/mdqd/empty.lcmlog"
cat > "$W/mdqd/mdqd.yaml" << 'EOF'
%YAML:1.0
---
cameras:
  - name: cam0
    group: 1
    setup: eye-to-hand
    intrinsics: K.yaml
    board: "kalibr:april.yaml"
EOF
"$MDQD" --lcm-url "file://$W/mdqd/empty.lcmlog" --config "$W/mdqd/mdqd.yaml" --result "$W/mdqd/r.json" 2> "$W/mdqd/err"
[ $? -eq 3 ] && grep -q 'camera cam0 group 1 not calibrated' "$W/mdqd/err" && ok || bad "mdqd with a kalibr: board: $(cat "$W/mdqd/err")"
sed 's/kalibr:april.yaml/kalibr:gone.yaml/' "$W/mdqd/mdqd.yaml" > "$W/mdqd/mdqd_gone.yaml"
"$MDQD" --lcm-url "file://$W/mdqd/empty.lcmlog" --config "$W/mdqd/mdqd_gone.yaml" 2> "$W/mdqd/err2"
[ $? -eq 2 ] && grep -qF "$W/mdqd/gone.yaml: cannot open board file" "$W/mdqd/err2" && ok || bad "mdqd missing kalibr: board: $(cat "$W/mdqd/err2")"

# mdq-board's own Kalibr sheet, seen face on: a camera with f = 0.5 m x 100 dpi at 0.5 m,
# on the PNG and (when pdftoppm is installed) on the PDF as a printer's driver renders it.
"$BOARD" --board "$EX/board_kalibr_a4.yaml" --paper a4 --png "$W/ksheet.png" --pdf "$W/ksheet.pdf" \
    --dpi 100 > "$W/ksheet.out" || bad "kalibr sheet"
sheet_pose() { # sheet_pose IMAGE: detected with the Kalibr board, origin where mdq-board says
    wh=$(python3 -c "import struct,sys; print('%d %d' % struct.unpack('>II', open(sys.argv[1],'rb').read()[16:24]))" "$1")
    printf '%%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1968.503937, 0., 413., 0., 1968.503937, 584., 0., 0., 1. ]\nimage_width: %s\nimage_height: %s\n' \
        ${wh% *} ${wh#* } > "$W/Ks.yaml"
    rm -f "$W/ks.csv"
    "$DET" --quiet --intrinsics "$W/Ks.yaml" --board "$EX/board_kalibr_a4.yaml" --csv "$W/ks.csv" "$1" 2> "$W/ks.err" \
        || { echo "mdq-detect: $(cat "$W/ks.err")"; return 1; }
    python3 - "$W/ks.csv" "$W/ksheet.out" << 'EOF'
import csv, re, sys
r = next(csv.DictReader(open(sys.argv[1])))
ox, oy = map(float, re.search(r'at ([\d.]+) mm from the left and ([\d.]+) mm from the top',
                              open(sys.argv[2]).read()).groups())
px = 100 / 25.4            # px per mm on the sheet
# Origin pixel (OpenCV centres) -> camera frame at Z = 500 mm; Kalibr's y, z point the other
# way (Rx(180 deg): q = (0, 1, 0, 0)). Face on, the tilt is weakly determined: 0.5 mm.
want = [(ox * px - 0.5 - 413) / 1968.503937 * 500, (oy * px - 0.5 - 584) / 1968.503937 * 500, 500]
got = [float(r['cam_' + k]) for k in 'xyz']
q = [float(r['cam_q' + k]) for k in 'wxyz']
err = max(abs(a - b) for a, b in zip(got, want))
print('origin %s mm, expected %s, q %s, %s tags' % (got, want, q, r['tags']))
sys.exit(0 if err < 0.5 and abs(abs(q[1]) - 1) < 1e-4 and int(r['tags']) == 20 else 1)
EOF
}
sheet_pose "$W/ksheet.png" > "$W/ks.cmp" && ok || bad "Kalibr sheet PNG pose: $(cat "$W/ks.cmp")"
if command -v pdftoppm > /dev/null 2>&1; then
    pdftoppm -r 100 -gray -png -singlefile "$W/ksheet.pdf" "$W/ksheet_pdf" \
        && sheet_pose "$W/ksheet_pdf.png" > "$W/kspdf.cmp" && ok || bad "Kalibr sheet PDF pose: $(cat "$W/kspdf.cmp")"
fi

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
