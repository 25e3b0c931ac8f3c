#!/bin/sh
# test_repeat_cli.sh CALIBRATE EXAMPLES - mdq-calibrate on samples that repeat robot poses
# (docs/lib/refine.md "Repeated robot poses"): every row of the jhu pairs written 5 times (a camera
# streaming at a stopped robot, here with no new information at all) must not shrink the
# error bars: X as from the 42 rows (within 0.01 sigma), sigmas within 15 % of theirs (before the rule: / sqrt(5),
# 0.45x), the same "stations" in the JSON and a note on stderr. The jhu set itself repeats
# one robot pose (its samples 28 and 29: 1 um and 1.6e-05 rad apart, the camera 0.1 mm):
# 40 stations for its 41 inliers.
set -eu
CAL=$1
EX=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$CAL" --units m --input "$EX/jhu_pairs.csv" > "$T/one.json" 2> "$T/one.err"
awk '/^#/ || NR == 1 || !/[0-9]/ { print; next } { for (k = 0; k < 5; k++) print }' \
    "$EX/jhu_pairs.csv" > "$T/five.csv"
"$CAL" --units m --input "$T/five.csv" > "$T/five.json" 2> "$T/five.err"
python3 - "$T/one.json" "$T/five.json" "$T/n" <<'PY'
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
print('one:  stations %s of %s, sigma %.4g rad %.4g mm' % (a['stations'], a['samples'], a['sigma_rotation_rad'], a['sigma_translation_mm']))
print('five: stations %s of %s, sigma %.4g rad %.4g mm, factors %.3g %.3g' % (b['stations'], b['samples'], b['sigma_rotation_rad'], b['sigma_translation_mm'], b['repeat_factor_rotation'], b['repeat_factor_translation']))
inl = lambda r: r['samples'] - r['outliers']
assert a['stations'] == 40 and inl(a) == 41, (a['stations'], inl(a))
assert b['samples'] == 5 * a['samples'] and b['stations'] == a['stations'], b['stations']
dt = max(abs(x - y) for x, y in zip(a['translation_mm'], b['translation_mm']))
dq = max(abs(x - y) for x, y in zip(a['rotation_quaternion'], b['rotation_quaternion']))
assert dt < 0.01 * a['sigma_translation_mm'] and 2 * dq < 0.01 * a['sigma_rotation_rad'], (dt, dq)
for k in ('sigma_rotation_rad', 'sigma_translation_mm'):
    r = b[k] / a[k]
    assert 0.85 < r < 1.15, (k, r)
open(sys.argv[3], 'w').write('%d %d\n' % (inl(b), b['stations']))
PY
read -r n g < "$T/n"
grep -q "note: $n samples at $g distinct robot poses" "$T/five.err" || { cat "$T/five.err"; exit 1; }
grep -q "note: 41 samples at 40 distinct robot poses" "$T/one.err" || { cat "$T/one.err"; exit 1; }
echo "test_repeat_cli: ok"
