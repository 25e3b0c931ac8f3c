#!/bin/sh
# mdq-calibrate --method reprojection end to end: rendered stations with a known
# X (test_detect_gen) -> mdq-detect --csv --corners -> join-csv --by image -> mdq-calibrate
# --method reprojection: X within its error bars of the truth and closer than --method
# refined. Then bad corners files, each a one-line error (exit 1, nothing on stdout) or a
# flagged station (exit 0, named on stderr and in the JSON): a missing station, an unknown
# tag id, NaN, a corner outside the image, a station with 1 tag; and usage errors.
# usage: test_reproj_cli.sh MDQ_DETECT TEST_DETECT_GEN MDQ_CALIBRATE SRC_DIR WORK_DIR
set -eu
DET=$1 GEN=$2 CAL=$3 SRC=$4 W=$5
B=$SRC/examples/board_6x6.yaml
K=$SRC/examples/camera_1280x720.yaml
rm -rf "$W" && mkdir -p "$W/gen"
cd "$W"
"$GEN" "$B" "$K" gen 10 7
"$DET" --intrinsics "$K" --board "$B" --quiet --csv cam.csv --corners corners.csv gen
[ "$(head -1 corners.csv)" = "image,stamp_us,tag_id,corner,u_px,v_px" ] ||
    { echo "FAIL: corners header: $(head -1 corners.csv)"; exit 1; }
python3 "$SRC/scripts/join-csv" gen/robot.csv cam.csv --by image -o pairs.csv
R="--input pairs.csv --intrinsics $K --board $B"
"$CAL" --method reprojection $R --corners corners.csv > rep.json
# the pose-level baseline the method must beat: refined without the pose covariances
# (plain refined); with them (weighted) it is printed, not compared: on one cell
# the two are within each other's error bars (docs/benchmarks.md has the RMS over cells)
python3 -c 'import csv, sys
r = csv.reader(open(sys.argv[1])); w = csv.writer(open(sys.argv[2], "w", newline=""))
h = next(r); keep = [i for i, c in enumerate(h) if not c.startswith("cov_")]
for row in [h] + list(r): w.writerow([row[i] for i in keep])' pairs.csv pairs_nocov.csv
"$CAL" --input pairs_nocov.csv > ref.json
"$CAL" --input pairs.csv > wref.json

python3 - rep.json ref.json gen/truth.txt wref.json <<'PY'
import json, math, sys
rep, ref = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
wref = json.load(open(sys.argv[4]))
t = [float(v) for v in open(sys.argv[3]).read().split()]
def err(r):
    q, p = r["rotation_quaternion"], r["translation_mm"]
    return (2 * math.acos(min(1.0, abs(sum(a * b for a, b in zip(q, t[:4]))))), math.dist(p, t[4:]))
er, et = err(rep)
fr, ft = err(ref)
wr, wt = err(wref)
print("reprojection: status %s, X err %.2e rad (sigma %.2e) %.4f mm (sigma %.4f); refined %.2e rad %.4f mm; weighted refined %.2e rad %.4f mm"
      % (rep["status"], er, rep["sigma_rotation_rad"], et, rep["sigma_translation_mm"], fr, ft, wr, wt))
if ref["weighted"] or not wref["weighted"]: sys.exit("FAIL: weighted flags of the two refined runs")
bad = []
if rep["status"] != "ok" or rep["method"] != "reprojection": bad.append("status/method")
if not (er < 4 * rep["sigma_rotation_rad"] and et < 4 * rep["sigma_translation_mm"]):
    bad.append("X not within 4 sigma")
if not et < ft: bad.append("translation not better than refined")
rp = rep["reprojection"]
if rp["corners"] != 1440 or len(rp["stations"]) != 10: bad.append("corners/stations count")
if bad: sys.exit("FAIL: " + "; ".join(bad))
PY

# --refine-intrinsics: fitted, or kept with a warning on stderr and in the JSON
"$CAL" --method reprojection $R --corners corners.csv --refine-intrinsics > ri.json 2> ri.txt
python3 - ri.json ri.txt <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["reprojection"]
warned = "warning: --refine-intrinsics" in open(sys.argv[2]).read()
print("--refine-intrinsics: refined %s, fx %.3f, warning '%s'"
      % (r["intrinsics_refined"], r["camera_matrix"][0], r["warning"]))
ok = (r["intrinsics_refined"] and not r["warning"] and abs(r["camera_matrix"][0] - 900) < 5) or \
     (not r["intrinsics_refined"] and r["warning"] and warned and r["camera_matrix"][0] == 900)
sys.exit(0 if ok else "FAIL: --refine-intrinsics result inconsistent")
PY

# one_line_error NAME ARGS...: exit 1, nothing on stdout, exactly one line on stderr
one_line_error() {
    name=$1; shift
    rc=0
    "$CAL" "$@" > out.txt 2> err.txt || rc=$?
    if [ $rc -ne 1 ] || [ -s out.txt ] || [ "$(wc -l < err.txt)" -ne 1 ]; then
        echo "FAIL: $name: exit $rc, stdout $(wc -c < out.txt) bytes, stderr:"; cat err.txt; exit 1
    fi
    echo "$name: $(cat err.txt)"
}
# flagged NAME REASON CORNERS: exit 0, the station named on stderr and flagged in the JSON
flagged() {
    name=$1 reason=$2; shift 2
    "$CAL" --method reprojection $R --corners "$1" > out.json 2> err.txt ||
        { echo "FAIL: $name: exit $?"; cat err.txt; exit 1; }
    grep -q "station not in the reprojection fit: $reason" err.txt ||
        { echo "FAIL: $name: stderr"; cat err.txt; exit 1; }
    python3 -c "
import json, sys
r = json.load(open('out.json'))
s = [x for x in r['reprojection']['stations'] if x['outlier']]
sys.exit(0 if len(s) == 1 and s[0]['reason'] == '$reason' and s[0]['line'] == 4 else 'FAIL: $name: ' + str(s))"
    echo "$name: $(grep 'station not' err.txt)"
}

IM2=$(sed -n 3p pairs.csv | cut -d, -f1)   # the second station (line 3) ... 
IM3=$(sed -n 4p pairs.csv | cut -d, -f1)   # ... and the third (line 4)
grep -v "^$IM3," corners.csv > missing.csv
flagged "missing station" "no corners" missing.csv
awk -F, -v im="$IM3" 'NR == 1 || $1 != im || $3 == 7' corners.csv > onetag.csv
flagged "station with 1 tag" "fewer than 2 tags" onetag.csv
sed '5s/^\([^,]*,[^,]*\),[0-9]*,/\1,999,/' corners.csv > unknown.csv
one_line_error "unknown tag id" --method reprojection $R --corners unknown.csv
grep -q "tag 999 is not on the board" err.txt || { echo "FAIL: unknown id message"; exit 1; }
sed '6s/,[^,]*$/,nan/' corners.csv > nan.csv
one_line_error "NaN" --method reprojection $R --corners nan.csv
grep -q "nan.csv:6:.*not a finite number" err.txt || { echo "FAIL: NaN message"; exit 1; }
sed '7s/^\(\([^,]*,\)\{4\}\)[^,]*,/\15000.0,/' corners.csv > outside.csv
one_line_error "corner outside the image" --method reprojection $R --corners outside.csv
grep -q "outside.csv:7:.*outside the 1280x720 image" err.txt || { echo "FAIL: outside message"; exit 1; }
printf 'image,stamp_us,tag_id,corner,u_px\n' > nocol.csv
one_line_error "missing column" --method reprojection $R --corners nocol.csv
sed 's|^gen/|other/x|' corners.csv > otherrun.csv
one_line_error "corners of another run" --method reprojection $R --corners otherrun.csv
head -3 corners.csv > dup.csv; sed -n 3p corners.csv >> dup.csv
one_line_error "duplicated corner" --method reprojection $R --corners dup.csv
cut -d, -f2- pairs.csv > noimage.csv
one_line_error "pairs without image" --method reprojection --input noimage.csv \
    --intrinsics "$K" --board "$B" --corners corners.csv
one_line_error "no such corners file" --method reprojection $R --corners nosuch.csv
rc=0; "$CAL" --method reprojection --input pairs.csv --corners corners.csv 2> err.txt || rc=$?
[ $rc -eq 2 ] || { echo "FAIL: usage error exit $rc"; exit 1; }
rc=0; "$CAL" --input pairs.csv --corners corners.csv 2> err.txt || rc=$?
[ $rc -eq 2 ] || { echo "FAIL: --corners without reprojection exit $rc"; exit 1; }
echo "test_reproj_cli: ok"
