#!/bin/sh
# test_calibrate_weighted.sh - mdq-calibrate with cov_00..cov_55 columns:
# weighted refinement on a mixed-distance set (bench/weighted_bench.c --csv: the noise drawn
# from the stated covariances, the true X in a comment), units, the offline pairing path,
# rows without covariance, and bad covariance input (one line, non-zero exit, no JSON).
# usage: test_calibrate_weighted.sh path/to/mdq-calibrate path/to/mdq-weighted-bench
set -u
CAL=$1
GEN=$2
. "$(dirname "$0")/testlib.sh"

# err.py CSV JSON: prints "rot_rad trans_mm sigma_rot sigma_trans" of X against the truth
cat > "$T/err.py" <<'EOF'
import json, math, sys
truth = None
for line in open(sys.argv[1]):
    if line.startswith("# X "):
        truth = [float(v) for v in line.split()[2:]]
d = json.load(open(sys.argv[2]))
q, t = d["rotation_quaternion"], d["translation_mm"]
dot = abs(sum(a * b for a, b in zip(q, truth[:4])))
rot = 2.0 * math.acos(min(1.0, dot))
tr = math.sqrt(sum((a - b) ** 2 for a, b in zip(t, truth[4:])))
print(rot, tr, d.get("sigma_rotation_rad"), d.get("sigma_translation_mm"))
EOF
# fields JSON KEY...: the values (JSON, "absent" when missing), space separated, one python
fields() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(' '.join(json.dumps(d.get(k, 'absent')) for k in sys.argv[2:]))" "$@"; }

# 1. weighted vs unweighted on the same stations (same seed, with and without cov_*)
for seed in 11 14; do
    "$GEN" --csv "$T/w.csv" --n 20 --seed $seed
    "$GEN" --csv "$T/u.csv" --n 20 --seed $seed --no-cov
    "$CAL" --input "$T/w.csv" > "$T/w.json" 2> "$T/w.err" || fail "weighted run $seed" "$(cat "$T/w.err")"
    "$CAL" --input "$T/u.csv" > "$T/u.json" 2> "$T/u.err" || fail "unweighted run $seed" "$(cat "$T/u.err")"
    got=$(fields "$T/w.json" weighted samples_with_covariance)
    [ "$got" = "true 20" ] && pass "seed $seed: weighted: true, 20 samples with covariance" \
        || fail "seed $seed weighted fields" "$got"
    got=$(fields "$T/u.json" weighted samples_with_covariance covariance_scale)
    [ "$got" = 'false 0 null' ] && pass "seed $seed: no cov_* columns: weighted: false" \
        || fail "seed $seed unweighted fields" "$got"
    set -- $(python3 "$T/err.py" "$T/w.csv" "$T/w.json") $(python3 "$T/err.py" "$T/u.csv" "$T/u.json")
    echo "     seed $seed: weighted err $1 rad $2 mm (sigma $3, $4), unweighted $5 rad $6 mm"
    python3 -c "import sys; a=[float(v) for v in sys.argv[1:]]; sys.exit(not (a[0] < a[4] and a[1] < a[5] and a[0] < 4*a[2] and a[1] < 4*a[3]))" "$@" \
        && pass "seed $seed: weighted error below unweighted, within 4 sigma" \
        || fail "seed $seed errors" "$*"
done

# 2. --units m: the covariance's translation block is scaled with the translations
"$GEN" --csv "$T/w.csv" --n 20 --seed 21
"$GEN" --csv "$T/m.csv" --n 20 --seed 21 --units m
"$CAL" --input "$T/w.csv" > "$T/w.json" && "$CAL" --units m --input "$T/m.csv" > "$T/m.json" \
    || fail "units runs" "exit"
python3 - "$T/w.json" "$T/m.json" <<'EOF' && pass "--units m: the same weighted X and sigmas as mm" || fail "--units m" "differs"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["weighted"] and b["weighted"]
assert max(abs(x - y) for x, y in zip(a["translation_mm"], b["translation_mm"])) < 1e-4
assert abs(a["sigma_translation_mm"] / b["sigma_translation_mm"] - 1) < 1e-4
assert abs(a["sigma_rotation_rad"] / b["sigma_rotation_rad"] - 1) < 1e-4
EOF

# 3. offline pairing (--robot / --camera): the camera rows keep their covariances
"$GEN" --csv "$T/c.csv" --robot-csv "$T/r.csv" --n 20 --seed 21
"$CAL" --robot "$T/r.csv" --camera "$T/c.csv" --clock-offset 0 > "$T/p.json" 2> "$T/p.err" \
    || fail "offline pairing run" "$(cat "$T/p.err")"
python3 - "$T/w.json" "$T/p.json" <<'EOF' && pass "offline pairing: weighted, the same X as the pairs file" || fail "offline pairing" "$(tail -5 "$T/p.json")"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert b["weighted"] and b["samples_with_covariance"] == 20 and b["paired"] == 20
assert max(abs(x - y) for x, y in zip(a["translation_mm"], b["translation_mm"])) < 1e-6
EOF

# 4. some rows without covariance (empty cov_* fields, as mdq-detect writes them)
"$GEN" --csv "$T/e.csv" --n 20 --seed 21 --empty-cov 3
"$CAL" --input "$T/e.csv" > "$T/e.json" 2> "$T/e.err" || fail "empty-cov run" "$(cat "$T/e.err")"
[ "$(fields "$T/e.json" weighted samples_with_covariance)" = "true 17" ] \
    && grep -q "only 17 of 20 samples have a covariance (cov_\*): the others weighted by the mean stated" "$T/e.err" \
    && pass "3 rows without covariance: weighted (mixed rule), 17 counted, a note" \
    || fail "empty-cov" "$(cat "$T/e.err")"

# 4b. covariances stated 4x too small / large in variance, X unchanged. Too small: the
# fit's common factor (docs/lib/refine.md "Robot noise", covariance_factor ~ 4) scales them, the
# sigmas with it: status ok, a note, X within 4 sigma of the truth (before that factor the
# sigmas were from the stated covariances and the verdict was weak). Too large: a warning,
# the sigmas conservative, still ok.
for f in 0.25 4; do
    "$GEN" --csv "$T/f.csv" --n 20 --seed 21 --cov-factor $f
    "$CAL" --input "$T/f.csv" > "$T/f.json" 2> "$T/f.err" || fail "cov-factor $f run" "$(cat "$T/f.err")"
    msg="warning: covariance_scale"; [ "$f" = 0.25 ] && msg="note: covariance_factor"
    grep -q "$msg" "$T/f.err" && pass "covariances x $f: $(cat "$T/f.err")" \
        || fail "cov-factor $f message" "$(cat "$T/f.err")"
    got=$(fields "$T/f.json" status)
    [ "$got" = '"ok"' ] && pass "covariances x $f: status $got" \
        || fail "cov-factor $f status" "$got (want ok)"
    e=$(python3 "$T/err.py" "$T/f.csv" "$T/f.json")
    python3 -c "import sys; r,t,a,b=map(float,sys.argv[1:]); sys.exit(0 if r < 4*a and t < 4*b else 1)" $e \
        && pass "covariances x $f: X within 4 sigma (err, sigma: $e; covariance_factor $(fields "$T/f.json" covariance_factor))" \
        || fail "cov-factor $f error" "$e"
done
"$CAL" --input "$T/w.csv" > /dev/null 2> "$T/w.err"
[ ! -s "$T/w.err" ] && pass "right covariances: no warning" || fail "right covariances" "$(cat "$T/w.err")"

# 4d. a robot's own per-station error (0.02 mm / 0.002 deg, mdq-sim's default; 0.1 / 0.01)
# beside the camera covariances: the fit's common variances take it (lib/mdq.h "Robot
# noise"): status ok, no covariance warning, robot_noise_* reported, X within 4 sigma
for re in "0.02 0.002" "0.1 0.01"; do
    set -- $re
    for seed in 31 32 33; do
        "$GEN" --csv "$T/r$seed.csv" --n 20 --seed $seed --robot-error-mm $1 --robot-error-deg $2
        "$CAL" --input "$T/r$seed.csv" > "$T/r.json" 2> "$T/r.err" || fail "robot error run" "$(cat "$T/r.err")"
        got=$(fields "$T/r.json" status weighted)
        sc=$(fields "$T/r.json" covariance_scale covariance_scale_model robot_noise_rotation_rad robot_noise_translation_mm covariance_trend)
        e=$(python3 "$T/err.py" "$T/r$seed.csv" "$T/r.json")
        if [ "$got" = '"ok" true' ] && ! grep -q "warning: covariance_scale" "$T/r.err" \
            && python3 -c "import sys; r,t,a,b=map(float,sys.argv[1:]); sys.exit(0 if r < 4*a and t < 4*b else 1)" $e; then
            pass "robot error $1 mm $2 deg, seed $seed: ok, no warning (scale, model, robot noise, trend: $sc; err, sigma: $e)"
        else
            fail "robot error $1 $2 seed $seed" "$got $sc $e $(cat "$T/r.err")"
        fi
    done
done
# the 4x-too-small covariances with the robot error too: both common terms, still ok
"$GEN" --csv "$T/rs.csv" --n 20 --seed 21 --cov-factor 0.25 --robot-error-mm 0.02 --robot-error-deg 0.002
"$CAL" --input "$T/rs.csv" > "$T/rs.json" 2> "$T/rs.err"
e=$(python3 "$T/err.py" "$T/rs.csv" "$T/rs.json")
grep -q "note: covariance_factor" "$T/rs.err" && [ "$(fields "$T/rs.json" status)" = '"ok"' ] \
    && python3 -c "import sys; r,t,a,b=map(float,sys.argv[1:]); sys.exit(0 if r < 4*a and t < 4*b else 1)" $e \
    && pass "robot error and covariances 4x too small: note, ok, X within 4 sigma ($(fields "$T/rs.json" covariance_factor covariance_scale_model covariance_trend); err, sigma: $e)" \
    || fail "robot error and x0.25" "$(fields "$T/rs.json" status covariance_factor covariance_scale_model covariance_trend) $e $(cat "$T/rs.err")"

# 4c. mixed (half the rows without covariance, docs/lib/refine.md "Mixed buffers"): weighted, X within
# 4 sigma of the truth; the covariance check (over the rows with one) still catches 4x too small
"$GEN" --csv "$T/h.csv" --n 30 --seed 23 --empty-cov 15
"$CAL" --input "$T/h.csv" > "$T/h.json" 2> "$T/h.err" || fail "half-cov run" "$(cat "$T/h.err")"
python3 "$T/err.py" "$T/h.csv" "$T/h.json" | {
    read -r rot tr srot str
    python3 -c "import sys; r,t,a,b=map(float,sys.argv[1:]); sys.exit(0 if r < 4*a and t < 4*b else 1)" \
        "$rot" "$tr" "$srot" "$str" && echo "ok   half without covariance: err $rot rad $tr mm, sigma $srot rad $str mm" \
        || echo "FAIL half without covariance: err $rot rad $tr mm, sigma $srot rad $str mm"
} | tee "$T/h.res"
grep -q "^FAIL" "$T/h.res" && failures=$((failures + 1))
[ "$(fields "$T/h.json" weighted samples_with_covariance status)" = 'true 15 "ok"' ] \
    && grep -q "the others weighted by variances estimated from their own residuals" "$T/h.err" \
    && pass "15 of 30 rows without covariance: weighted, status ok, a note" \
    || fail "half-cov fields" "$(fields "$T/h.json" weighted samples_with_covariance status) $(cat "$T/h.err")"
"$GEN" --csv "$T/g.csv" --n 30 --seed 23 --empty-cov 15 --cov-factor 0.25
"$CAL" --input "$T/g.csv" > "$T/g.json" 2> "$T/g.err" || fail "half-cov x0.25 run" "$(cat "$T/g.err")"
grep -q "warning: covariance_scale" "$T/g.err" && [ "$(fields "$T/g.json" status)" = '"weak"' ] \
    && pass "half without covariance, the rest 4x too small: warning, weak" \
    || fail "half-cov x0.25" "$(fields "$T/g.json" status) $(cat "$T/g.err")"

# 5. bad input: one line on stderr, non-zero exit, nothing on stdout
bad() { # name expected-text args...
    name=$1; want=$2; shift 2
    "$CAL" "$@" > "$T/bad.out" 2> "$T/bad.err"
    rc=$?
    if [ $rc -ne 0 ] && [ ! -s "$T/bad.out" ] && [ "$(wc -l < "$T/bad.err")" -eq 1 ] && grep -q "$want" "$T/bad.err"; then
        pass "$name: $(cat "$T/bad.err")"
    else
        fail "$name" "rc $rc, stderr: $(cat "$T/bad.err")"
    fi
}
"$GEN" --csv "$T/nan.csv" --n 20 --seed 21 --bad-cov nan
bad "NaN covariance entry" "cov_03" --input "$T/nan.csv"
"$GEN" --csv "$T/npd.csv" --n 20 --seed 21 --bad-cov notpd
bad "covariance not positive definite" "not positive definite" --input "$T/npd.csv"
cut -d, -f1-35 "$T/w.csv" > "$T/part.csv"
bad "20 of the 21 cov_* columns" "no 'cov_55'" --input "$T/part.csv"
bad "cov_* with --invert-cam" "invert-cam" --invert-cam --input "$T/w.csv"
"$GEN" --csv "$T/nanc.csv" --robot-csv "$T/r.csv" --n 20 --seed 21 --bad-cov nan
bad "offline pairing: NaN covariance entry" "cov_03" --robot "$T/r.csv" --camera "$T/nanc.csv" --clock-offset 0

# 6. --method mdq ignores the columns (no weighted field: no refinement)
"$CAL" --method mdq --input "$T/w.csv" > "$T/mdq.json" 2>/dev/null
got=$(fields "$T/mdq.json" weighted)
[ "$got" = '"absent"' ] && pass "--method mdq: cov_* read, no weighted field" || fail "--method mdq" "$got"

[ $failures -eq 0 ] && echo "all passed" || echo "$failures failed"
[ $failures -eq 0 ]
