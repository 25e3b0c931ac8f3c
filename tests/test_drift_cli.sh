#!/bin/sh
# test_drift_cli.sh - mdq-calibrate --reference: a drift-free set is consistent (exit 0), a set
# whose camera moved by 0.3 deg / 1 mm is not (exit 3, the change within 30 %), and the bad
# references are refused with one line naming the file (exit 1): another setup, other units,
# without sigma, an unusable status, a camera not in an mdqd result, not JSON, not found.
# usage: test_drift_cli.sh BIN_DIR SRC_DIR
set -u
BIN=$1
SRC=$2
. "$(dirname "$0")/testlib.sh"
GEN="python3 $SRC/tests/drift_pairs.py"
$GEN 40 1 99 0 0 > "$T/a.csv"
$GEN 30 2 0 0.3 1 > "$T/bumped.csv"
$GEN 30 3 99 0 0 > "$T/same.csv"
"$BIN/mdq-calibrate" --input "$T/a.csv" > "$T/ref.json" 2> /dev/null || fail reference "calibration failed"

# field.py JSON: "consistent rotation_deg translation_mm sigma_units" of "verification"
cat > "$T/field.py" <<'PY'
import json, sys
v = json.load(open(sys.argv[1]))["verification"]
print(str(v["consistent"]).lower(), v["rotation_deg"], v["translation_mm"], v["sigma_units"])
PY
"$BIN/mdq-calibrate" --input "$T/same.csv" --reference "$T/ref.json" > "$T/s.json" 2> "$T/s.err"
rc=$?
set -- $(python3 "$T/field.py" "$T/s.json")
if [ $rc = 0 ] && [ "$1" = true ] && [ ! -s "$T/s.err" ]; then pass "drift-free set consistent ($4 sigma)"
else fail "drift-free set" "exit $rc, consistent $1, $(cat "$T/s.err")"; fi

"$BIN/mdq-calibrate" --input "$T/bumped.csv" --reference "$T/ref.json" > "$T/b.json" 2> "$T/b.err"
rc=$?
set -- $(python3 "$T/field.py" "$T/b.json")
ok=$(python3 -c "print(int(abs($2 / 0.3 - 1) < 0.3 and abs($3 - 1) < 0.3))")
if [ $rc = 3 ] && [ "$1" = false ] && [ "$ok" = 1 ] && grep -q "not consistent with --reference" "$T/b.err"
then pass "bumped set: exit 3, $2 deg / $3 mm ($4 sigma)"
else fail "bumped set" "exit $rc, consistent $1, $2 deg, $3 mm"; fi

# refusals: exit 1, one line naming the reference
refused() { # name expected-text args...
    name=$1; want=$2; shift 2
    "$BIN/mdq-calibrate" "$@" > "$T/out" 2> "$T/err"
    rc=$?
    if [ $rc = 1 ] && [ "$(wc -l < "$T/err")" = 1 ] && grep -q -- "$want" "$T/err" && [ ! -s "$T/out" ]
    then pass "refused: $name"
    else fail "refused: $name" "exit $rc: $(cat "$T/err")"; fi
}
refused "another setup" "ref.json: is eye-to-hand, not eye-in-hand" --setup eye-in-hand \
    --input "$T/same.csv" --reference "$T/ref.json"
refused "other units" "ref.json: units mm / mm (robot / camera), not m / m" --units m \
    --input "$T/same.csv" --reference "$T/ref.json"
sed 's/"sigma_rotation_rad": [^,]*/"sigma_rotation_rad": null/' "$T/ref.json" > "$T/nosigma.json"
refused "without sigma" "nosigma.json: a reference without sigma" --input "$T/same.csv" \
    --reference "$T/nosigma.json"
sed 's/"status": "ok"/"status": "ambiguous"/' "$T/ref.json" > "$T/amb.json"
refused "unusable status" "amb.json: status \"ambiguous\" is not usable" --input "$T/same.csv" \
    --reference "$T/amb.json"
refused "camera not in the result" "no calibration for camera \"ca_7\"" --input "$T/same.csv" \
    --reference "ca_7=$SRC/tests/golden/mdqd-demo.result.json"
head -c 300 "$T/ref.json" > "$T/cut.json"
refused "not JSON" "cut.json: not JSON" --input "$T/same.csv" --reference "$T/cut.json"
refused "not found" "none.json: cannot open" --input "$T/same.csv" --reference "$T/none.json"
"$BIN/mdq-calibrate" --method mdq --input "$T/same.csv" --reference "$T/ref.json" > /dev/null 2> "$T/err"
[ $? = 2 ] && grep -q "needs --method refined" "$T/err" && pass "--method mdq: usage error" ||
    fail "--method mdq" "$(cat "$T/err")"
[ $failures = 0 ] || { echo "$failures failure(s)"; exit 1; }
