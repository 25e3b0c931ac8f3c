#!/bin/sh
# test_change_point.sh - mdq-calibrate's held-out error and change point (judge_holdout.h,
# docs/mdq-calibrate.md "Held-out error and change point") on sets from
# bench/holdout_bench.c --csv (station i on input line i + 2):
#   1. a camera bumped by 0.3 deg / 1 mm after station 20 of 40 (the base: status ok, no
#      word of the change): inconsistent, exit 3, change_point.line within 2 of line 22, the
#      change's rotation within 30 %, the advice; the lines after it alone (and before it):
#      ok, no change point; --format refused with the status line;
#   2. drift-free sets: ok, change_point null, the held-out fields, held-out RMS / predicted
#      in 0.7-1.4, per-sample held-out errors.
# usage: test_change_point.sh path/to/mdq-calibrate path/to/mdq-holdout-bench
set -u
CAL=$1
GEN=$2
. "$(dirname "$0")/testlib.sh"
# py JSON EXPR: EXPR over d (the document), printed
py() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"; }

for seed in 1 2 3 4 5; do
    "$GEN" --csv "$T/b.csv" --n 40 --seed $seed --bump-after 20 --bump-deg 0.3 --bump-mm 1
    "$CAL" --input "$T/b.csv" > "$T/b.json" 2> "$T/b.err"
    rc=$?
    got=$(py "$T/b.json" 'd["status"], d["change_point"] is not None')
    [ $rc = 3 ] && [ "$got" = "inconsistent True" ] && pass "seed $seed bumped: inconsistent, exit 3" \
        || fail "seed $seed bumped" "exit $rc, $got, $(cat "$T/b.err")"
    line=$(py "$T/b.json" 'd["change_point"]["line"] if d["change_point"] else -99')
    [ "$line" -ge 20 ] && [ "$line" -le 24 ] && pass "seed $seed: change_point line $line (truth 22)" \
        || fail "seed $seed change_point line" "$line, want 20..24"
    rot=$(py "$T/b.json" 'd["change_point"]["rotation_deg"] if d["change_point"] else 0')
    python3 -c "import sys; sys.exit(0 if abs($rot / 0.3 - 1) < 0.3 else 1)" \
        && pass "seed $seed: change rotation $rot deg (truth 0.3)" || fail "seed $seed change rotation" "$rot"
    grep -q "change at input line $line.*calibrate from the samples after it" "$T/b.err" \
        && pass "seed $seed: the status line names the line and the advice" \
        || fail "seed $seed status line" "$(cat "$T/b.err")"
    # the advice: the lines after the change alone, and before it
    { head -1 "$T/b.csv"; tail -n +"$line" "$T/b.csv"; } > "$T/after.csv"
    head -n $((line - 1)) "$T/b.csv" > "$T/before.csv"
    for part in after before; do
        "$CAL" --input "$T/$part.csv" > "$T/$part.json" 2> "$T/$part.err"
        rc=$?
        got=$(py "$T/$part.json" 'd["status"], d["change_point"]')
        [ $rc = 0 ] && [ "$got" = "ok None" ] && pass "seed $seed: the lines $part it: ok" \
            || fail "seed $seed lines $part" "exit $rc, $got, $(cat "$T/$part.err")"
    done
done
"$CAL" --input "$T/b.csv" --format yaml > "$T/f.out" 2> "$T/f.err"
rc=$?
[ $rc = 3 ] && [ ! -s "$T/f.out" ] && grep -q "inconsistent: the residuals change" "$T/f.err" \
    && pass "--format yaml on a bumped set: refused, exit 3, status line" \
    || fail "--format yaml bumped" "exit $rc, $(cat "$T/f.err")"

for seed in 11 12 13 14 15 16 17 18 19 20; do
    "$GEN" --csv "$T/g.csv" --n 40 --seed $seed
    "$CAL" --input "$T/g.csv" > "$T/g.json" 2> "$T/g.err"
    rc=$?
    got=$(py "$T/g.json" 'd["status"], d["change_point"], d["holdout_stations"]')
    [ $rc = 0 ] && [ "$got" = "ok None 40" ] && pass "seed $seed drift-free: ok, no change point" \
        || fail "seed $seed drift-free" "exit $rc, $got, $(cat "$T/g.err")"
    q=$(py "$T/g.json" 'd["holdout_rms_mm"] / d["holdout_predicted_rms_mm"]')
    python3 -c "import sys; sys.exit(0 if 0.7 < $q < 1.4 else 1)" \
        && pass "seed $seed: holdout_rms_mm / holdout_predicted_rms_mm $q" || fail "seed $seed ratio" "$q"
    got=$(py "$T/g.json" 'all(s["holdout_translation_mm"] >= s["translation_mm"] * 0.5 for s in d["samples_detail"]) and d["holdout_max_mm"] >= d["holdout_rms_mm"] and d["holdout_rms_deg"] > 0')
    [ "$got" = True ] && pass "seed $seed: per-sample held-out errors, max >= rms" \
        || fail "seed $seed per-sample" "$got"
done

[ $failures = 0 ] && echo "all passed" || echo "$failures failed"
[ $failures = 0 ]
