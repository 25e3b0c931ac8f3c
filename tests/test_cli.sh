#!/bin/sh
# test_cli.sh - end-to-end tests of mdq-calibrate on exact synthetic data from gen_pairs.
# usage: test_cli.sh path/to/mdq-calibrate path/to/gen_pairs
# The truth X is what this script passes to gen_pairs; it never comes from the tool.
set -u
CAL=$1
GEN=$2
. "$(dirname "$0")/testlib.sh"

# check.py JSON QW,QX,QY,QZ,X,Y,Z SETUP UNITS SAMPLES: fields, types, X against the truth.
cat > "$T/check.py" <<'EOF'
import json, math, sys
doc = json.load(open(sys.argv[1]))
truth = [float(v) for v in sys.argv[2].split(",")]
setup, units, samples = sys.argv[3], sys.argv[4], int(sys.argv[5])
def nums(key, n):
    v = doc[key]
    assert isinstance(v, list) and len(v) == n, key
    assert all(isinstance(x, (int, float)) and math.isfinite(x) for x in v), key
    return v
for key in ("residual", "condition", "residual_rotation_rad", "residual_translation_mm"):
    assert isinstance(doc[key], (int, float)) and math.isfinite(doc[key]), key
assert isinstance(doc["iterations"], int)
method = sys.argv[6] if len(sys.argv) > 6 else "refined"
assert doc["setup"] == setup and doc["method"] == method and doc["status"] == "ok", \
    (doc["setup"], doc["method"], doc["status"])
if method == "refined":   # exact data: tiny sigmas, one detail per row, no outlier
    for key in ("sigma_rotation_rad", "sigma_translation_mm"):
        assert isinstance(doc[key], (int, float)) and 0 <= doc[key] < 1e-6, (key, doc[key])
    det = doc["samples_detail"]
    assert len(det) == samples and not any(d["outlier"] for d in det), "samples_detail"
    assert doc["outliers"] == 0 and doc["observability"] == "observable"
else:
    assert doc.get("sigma_rotation_rad") is None and "samples_detail" not in doc
assert doc["units_in"] == units and doc["samples"] == samples, (doc["units_in"], doc["samples"])
nums("eigenvalues", 4)
dq, q, t = nums("dual_quaternion", 8), nums("rotation_quaternion", 4), nums("translation_mm", 3)
M = doc["matrix"]
assert len(M) == 4 and all(len(r) == 4 for r in M), "matrix shape"
assert M[3] == [0, 0, 0, 1], "matrix bottom row"

qt = truth[:4]
n = math.sqrt(sum(x * x for x in qt))
qt = [x / n for x in qt]
def qmul(a, b):
    return [a[0]*b[0] - a[1]*b[1] - a[2]*b[2] - a[3]*b[3],
            a[0]*b[1] + a[1]*b[0] + a[2]*b[3] - a[3]*b[2],
            a[0]*b[2] - a[1]*b[3] + a[2]*b[0] + a[3]*b[1],
            a[0]*b[3] + a[1]*b[2] - a[2]*b[1] + a[3]*b[0]]
conj = lambda a: [a[0], -a[1], -a[2], -a[3]]
e = qmul(conj(qt), q)                       # rotation error, angle without acos
ang = 2 * math.atan2(math.sqrt(e[1]**2 + e[2]**2 + e[3]**2), abs(e[0]))
dt = math.sqrt(sum((a - b) ** 2 for a, b in zip(t, truth[4:])))
assert ang < 1e-9, "rotation error %.3g rad" % ang
assert dt < 1e-6, "translation error %.3g mm" % dt
assert q[0] >= 0 and dq[:4] == q, "rotation_quaternion = P with w >= 0"
# dual part D = 1/2 t P, matrix = [R(q) | t]
D = [0.5 * x for x in qmul([0.0] + list(truth[4:]), qt if q[0] * qt[0] >= 0 else [-x for x in qt])]
assert max(abs(a - b) for a, b in zip(dq[4:], D)) < 1e-6, "dual part"
w, x, y, z = qt
R = [[1 - 2*(y*y + z*z), 2*(x*y - w*z), 2*(x*z + w*y)],
     [2*(x*y + w*z), 1 - 2*(x*x + z*z), 2*(y*z - w*x)],
     [2*(x*z - w*y), 2*(y*z + w*x), 1 - 2*(x*x + y*y)]]
for r in range(3):
    assert max(abs(M[r][c] - R[r][c]) for c in range(3)) < 1e-9, "matrix rotation row %d" % r
    assert abs(M[r][3] - truth[4 + r]) < 1e-6, "matrix translation"
print("rotation error %.2e rad, translation error %.2e mm" % (ang, dt))
EOF

# run_ok NAME TRUTH SETUP UNITS SAMPLES CAL-ARGS... (input on stdin of the call, from $IN)
# The expected "method" is refined (the default) unless the arguments say --method mdq.
run_ok() {
    name=$1 truth=$2 setup=$3 units=$4 samples=$5
    shift 5
    method=refined
    case " $* " in *" --method mdq "*) method=mdq ;; esac
    "$CAL" "$@" > "$T/out.json" 2> "$T/err.txt" < "$IN"
    rc=$?
    if [ $rc -ne 0 ]; then fail "$name" "exit $rc: $(cat "$T/err.txt")"; return; fi
    if [ -s "$T/err.txt" ]; then fail "$name" "stderr not empty: $(cat "$T/err.txt")"; return; fi
    if msg=$(python3 "$T/check.py" "$T/out.json" "$truth" "$setup" "$units" "$samples" \
                 $method 2>&1)
    then pass "$name ($msg)"
    else fail "$name" "$msg"
    fi
}

# run_bad NAME RC STDERR-PREFIX CAL-ARGS...: exit code, one stderr line with that prefix,
# nothing on stdout.
run_bad() {
    name=$1 want_rc=$2 prefix=$3
    shift 3
    "$CAL" "$@" > "$T/out.txt" 2> "$T/err.txt" < "${BAD_IN:-/dev/null}"
    rc=$?
    err=$(cat "$T/err.txt")
    lines=$(wc -l < "$T/err.txt")
    if [ $rc -ne "$want_rc" ]; then fail "$name" "exit $rc, want $want_rc ($err)"
    elif [ -s "$T/out.txt" ]; then fail "$name" "stdout not empty"
    elif [ "$lines" -ne 1 ]; then fail "$name" "stderr has $lines lines: $err"
    else
        case $err in
        "$prefix"*) pass "$name: $err" ;;
        *) fail "$name" "stderr '$err' does not start with '$prefix'" ;;
        esac
    fi
}

# run_refused NAME STATUS STDERR-PREFIX CAL-ARGS...: the input was read but gives no X: exit
# 1, one stderr line with that prefix, and on stdout the JSON result with that status, what
# was read (samples) and no transform (dual_quaternion null), so `> x.json` keeps the reason.
run_refused() {
    name=$1 want_status=$2 prefix=$3
    shift 3
    "$CAL" "$@" > "$T/out.txt" 2> "$T/err.txt" < /dev/null
    rc=$?
    err=$(cat "$T/err.txt")
    lines=$(wc -l < "$T/err.txt")
    if [ $rc -ne 1 ]; then fail "$name" "exit $rc, want 1 ($err)"
    elif [ "$lines" -ne 1 ]; then fail "$name" "stderr has $lines lines: $err"
    elif ! python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); sys.exit(0 if d["status"] == sys.argv[2] and d["dual_quaternion"] is None and d["translation_mm"] is None and isinstance(d["samples"], int) and d["message"] else 1)' "$T/out.txt" "$want_status"; then
        fail "$name" "stdout is not the $want_status JSON without X: $(head -c 300 "$T/out.txt")"
    else
        case $err in
        "$prefix"*) pass "$name: $err (JSON on stdout: $want_status)" ;;
        *) fail "$name" "stderr '$err' does not start with '$prefix'" ;;
        esac
    fi
}

X1="0.3,-0.5,0.7,0.2,120.5,-340.25,987.125"       # gen_pairs' default X
Y1="-0.1,0.8,0.3,-0.4,-55,210.75,44.5"
X2="0.05,0.9,-0.2,0.35,-1800.5,1500.25,-20.75"    # a second X, 2 m scale
Y2="0.7,0.1,0.1,-0.7,900,-1999.5,350"

# ---- exact data, both setups, mm and m, quaternion and FS100 angles
for setup in eye-to-hand eye-in-hand; do
    "$GEN" --setup $setup --n 12 --seed 1 > "$T/mm.csv"
    "$GEN" --setup $setup --n 12 --seed 1 --units m > "$T/m.csv"
    "$GEN" --setup $setup --n 15 --seed 2 --X "$X2" --Y "$Y2" --euler --stamp > "$T/euler.csv"
    "$GEN" --setup $setup --n 20 --seed 3 --X "$X2" --Y "$Y2" --units m --euler > "$T/euler_m.csv"
    IN=/dev/null
    run_ok "$setup mm --input" "$X1" $setup mm 12 --setup $setup --input "$T/mm.csv"
    run_ok "$setup mm --method mdq" "$X1" $setup mm 12 --setup $setup --method mdq \
        --input "$T/mm.csv"
    run_ok "$setup mm --method mdq --iterations 20" "$X1" $setup mm 12 --setup $setup \
        --method mdq --iterations 20 --input "$T/mm.csv"
    IN=$T/m.csv
    run_ok "$setup m stdin" "$X1" $setup m 12 --setup=$setup --units m
    IN=$T/euler.csv
    run_ok "$setup FS100 angles + stamp_us" "$X2" $setup mm 15 --setup $setup --method mdq
    IN=/dev/null
    run_ok "$setup FS100 angles m" "$X2" $setup m 20 --setup $setup --units=m --input "$T/euler_m.csv"
done

# default setup is eye-to-hand; --output writes the file and nothing to stdout
"$GEN" --n 8 --seed 4 --X "$X2" --Y "$Y2" > "$T/e2h.csv"
IN=$T/e2h.csv
run_ok "default setup" "$X2" eye-to-hand mm 8
"$CAL" --input "$T/e2h.csv" --output "$T/file.json" > "$T/out.txt" 2>&1
if [ $? -eq 0 ] && [ ! -s "$T/out.txt" ] && \
   python3 "$T/check.py" "$T/file.json" "$X2" eye-to-hand mm 8 > /dev/null 2>&1
then pass "--output FILE"
else fail "--output FILE" "$(cat "$T/out.txt")"
fi

# CRLF line ends, extra comments and blank lines
"$GEN" --n 9 --seed 9 --setup eye-in-hand --X "$X2" --Y "$Y2" |
    awk 'NR == 3 { print "# a comment"; print "" } { printf "%s\r\n", $0 }' > "$T/crlf.csv"
IN=$T/crlf.csv
run_ok "CRLF + comments" "$X2" eye-in-hand mm 9 --setup eye-in-hand

# streaming: 200 000 rows through a pipe with the O(1) closed form, in a few MB
if "$GEN" --n 200000 --seed 5 --units m |
   /usr/bin/time -f "%M" -o "$T/rss.txt" "$CAL" --units m --method mdq > "$T/big.json" \
       2> "$T/err.txt" &&
   msg=$(python3 "$T/check.py" "$T/big.json" "$X1" eye-to-hand m 200000 mdq 2>&1) &&
   [ "$(cat "$T/rss.txt")" -lt 8000 ]
then pass "200000 rows via stdin, --method mdq, max RSS $(cat "$T/rss.txt") kB ($msg)"
else fail "200000 rows via stdin" "$(cat "$T/err.txt") $msg RSS $(cat "$T/rss.txt" 2>/dev/null) kB"
fi

# ---- the refined method: a gross outlier is flagged and X stays exact; weak motion is
# flagged but given; past --max-samples it stops with a reason
"$GEN" --n 14 --seed 11 > "$T/outlier.csv"
# line 7 = the 5th data row: swap its camera quaternion's x and y (a wrong rotation)
awk -F, -v OFS=, 'NR == 7 { t = $12; $12 = $15; $15 = t } 1' "$T/outlier.csv" > "$T/outlier2.csv"
"$CAL" --input "$T/outlier2.csv" > "$T/out.json" 2> "$T/err.txt"
if [ $? -eq 0 ] && msg=$(python3 - "$T/out.json" "$X1" <<'PY' 2>&1
import json, math, sys
d = json.load(open(sys.argv[1])); truth = [float(v) for v in sys.argv[2].split(",")]
flagged = [x["line"] for x in d["samples_detail"] if x["outlier"]]
assert flagged == [7], "flagged lines %s" % flagged
assert d["outliers"] == 1 and d["status"] == "ok"
dt = math.sqrt(sum((a - b) ** 2 for a, b in zip(d["translation_mm"], truth[4:])))
assert dt < 1e-6, "translation error %.3g mm" % dt
print("line 7 flagged, translation error %.2e mm" % dt)
PY
)
then pass "refined: outlier flagged ($msg)"
else fail "refined: outlier flagged" "$msg $(cat "$T/err.txt")"
fi
"$GEN" --n 10 --seed 12 --max-angle 6 > "$T/weak.csv"
"$CAL" --input "$T/weak.csv" > "$T/out.json" 2> "$T/err.txt"
if [ $? -eq 0 ] && msg=$(python3 - "$T/out.json" <<'PY' 2>&1
import json, sys
d = json.load(open(sys.argv[1]))
assert d["status"] == "weak" and d["observability"] == "weak", (d["status"], d["observability"])
ax = d["suggested_axis"]
assert abs(sum(a * a for a in ax) - 1) < 1e-9, ax
print("status weak, suggested axis %s" % ["%.3f" % a for a in ax])
PY
)
then pass "refined: weak motion flagged ($msg)"
else fail "refined: weak motion flagged" "$msg $(cat "$T/err.txt")"
fi
"$GEN" --n 40 --seed 13 > "$T/forty.csv"
run_bad "refined: over --max-samples" 1 "mdq-calibrate: $T/forty.csv:35: more than 32 samples" \
    --max-samples 32 --input "$T/forty.csv"
run_bad "--max-samples bogus" 2 "mdq-calibrate: bad --max-samples" --max-samples 2
run_bad "--iterations bogus" 2 "mdq-calibrate: bad --iterations" --iterations -1

# --help
if "$CAL" --help > "$T/out.txt" 2> "$T/err.txt" && grep -q "^usage: mdq-calibrate" "$T/out.txt" &&
   [ ! -s "$T/err.txt" ]
then pass "--help"
else fail "--help" "exit or output wrong"
fi

# ---- bad data. good.csv: line 1 comment, line 2 header, data rows on lines 3..14.
# Columns: 1 cam_qz, 2 robot_z, 3 note, 4 cam_x, 5..8 robot_qy,qw,qz,qx, 9 robot_x, 10 cam_qw,
# 11 cam_y, 12 cam_qx, 13 robot_y, 14 cam_z, 15 cam_qy
"$GEN" --n 12 --seed 6 > "$T/good.csv"
G=$T/good.csv
edit() { awk -F, -v OFS=, "$1" "$G" > "$T/$2"; }
edit 'NR==7 { NF = NF - 1 } 1' short.csv
edit 'NR==6 { $2 = "12.5abc" } 1' nonnum.csv
edit 'NR==8 { $4 = "nan" } 1' nan.csv
edit 'NR==5 { $9 = "-inf" } 1' inf.csv
edit 'NR==11 { $2 = "" } 1' emptyfield.csv
edit 'NR==9 { $5 = 0; $6 = 0; $7 = 0; $8 = 0 } 1' zeroq.csv
edit 'NR==10 { $1 *= 2; $10 *= 2; $12 *= 2; $15 *= 2 } 1' nonunit.csv
edit '{ $10 = ""; sub(/,,/, ",") } 1' nocolumn.csv
head -n 4 "$G" > "$T/two.csv"
head -n 2 "$G" > "$T/headeronly.csv"
: > "$T/empty.csv"
"$GEN" --n 12 --seed 7 --degenerate > "$T/degenerate.csv"

run_bad "short row" 1 "mdq-calibrate: $T/short.csv:7: " --input "$T/short.csv"
run_bad "non-number" 1 "mdq-calibrate: $T/nonnum.csv:6: " --input "$T/nonnum.csv"
run_bad "NaN" 1 "mdq-calibrate: $T/nan.csv:8: " --input "$T/nan.csv"
run_bad "Inf" 1 "mdq-calibrate: $T/inf.csv:5: " --input "$T/inf.csv"
run_bad "empty field" 1 "mdq-calibrate: $T/emptyfield.csv:11: " --input "$T/emptyfield.csv"
run_bad "zero quaternion" 1 "mdq-calibrate: $T/zeroq.csv:9: " --input "$T/zeroq.csv"
run_bad "non-unit quaternion" 1 "mdq-calibrate: $T/nonunit.csv:10: " --input "$T/nonunit.csv"
run_bad "missing column" 1 "mdq-calibrate: $T/nocolumn.csv:2: header has no column 'cam_qw'" \
    --input "$T/nocolumn.csv"
run_refused "fewer than 3 samples" too-few "mdq-calibrate: $T/two.csv: too few samples" --input "$T/two.csv"
run_refused "header only" too-few "mdq-calibrate: $T/headeronly.csv: too few samples" \
    --input "$T/headeronly.csv"
run_bad "empty file" 1 "mdq-calibrate: $T/empty.csv: " --input "$T/empty.csv"
# every rotation about one axis: a four-axis robot (test_fourdof_cli: partial, exit 3); said
# to be six-axis, no X
run_refused "degenerate motion" degenerate "mdq-calibrate: $T/degenerate.csv: degenerate motion" \
    --dof 6 --input "$T/degenerate.csv"
run_bad "missing file" 1 "mdq-calibrate: $T/nope.csv: cannot open" --input "$T/nope.csv"
BAD_IN=$T/short.csv run_bad "stdin, short row" 1 "mdq-calibrate: <stdin>:7: "
run_bad "unknown option" 2 "mdq-calibrate: unknown option '--frobnicate'" --frobnicate
run_bad "--method bogus" 2 "mdq-calibrate: unknown --method 'bogus'" --method bogus
run_bad "--setup bogus" 2 "mdq-calibrate: unknown --setup" --setup sideways
run_bad "--units bogus" 2 "mdq-calibrate: unknown --units" --units cm
run_bad "missing value" 2 "mdq-calibrate: option --input needs a value" --input

# the same degenerate data must fail in the other setup too
"$GEN" --n 12 --seed 8 --degenerate --setup eye-in-hand > "$T/degenerate2.csv"
run_refused "degenerate motion eye-in-hand" degenerate "mdq-calibrate: $T/degenerate2.csv: degenerate" \
    --dof 6 --setup eye-in-hand --input "$T/degenerate2.csv"
# without --dof: partial, exit 3, no format output
for f in degenerate degenerate2; do
    su=eye-to-hand; [ $f = degenerate2 ] && su=eye-in-hand
    "$CAL" --setup $su --input "$T/$f.csv" > "$T/out.txt" 2> "$T/err.txt"; rc=$?
    if [ $rc -eq 3 ] && grep -q '"status": "partial"' "$T/out.txt" && grep -q -- "--fix-axis" "$T/err.txt"
    then pass "one-axis motion ($su): partial, exit 3"
    else fail "one-axis motion ($su)" "exit $rc: $(cat "$T/err.txt")"; fi
done

if [ $failures -ne 0 ]; then echo "$failures test(s) failed"; exit 1; fi
echo "all CLI tests passed"
