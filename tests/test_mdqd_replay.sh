#!/bin/sh
# Replay a simulated dual-arm log through mdqd with file://, check both cameras against the
# truth, publish into a log and read it back with mdq-emit; bad invocations fail in one line.
#   usage: test_mdqd_replay.sh BIN_DIR EXAMPLES_DIR
set -eu
BIN=$1; EX=$2; T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
HERE=$(cd "$(dirname "$0")" && pwd)
"$BIN/mdq-sim" --out "$T/sim.lcmlog" --truth "$T/truth.json" --board "$EX/sim_board.yaml" \
    --intrinsics "$EX/sim_camera.yaml" --seed 5 --stations 9 --running --clock-offset-us -35000
# weighted (the default): mdq-sim's per-station robot error (0.02 mm, 0.002 deg) is taken by
# the fit's common variances (docs/lib/refine.md "Robot noise"; covariance_scale > 1 of the camera's
# covariances alone, robot_noise_* > 0), so the status is ok.
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$EX/mdqd.yaml" \
    --publish-url "file://$T/out.lcmlog?mode=w" --result "$T/result.json"
python3 "$HERE/mdqd_check.py" "$T/result.json" "$T/truth.json" 0.5 0.1
python3 -c "
import json,sys; r=json.load(open('$T/result.json'))
o=r[0]['clock_offset_us']; print('estimated clock offset', o)
sys.exit(0 if abs(o+35000) < 5000 else 1)"
# weighted, status ok although the camera covariances alone are too small for some camera
# (covariance_scale > 1.5 there): the common per-station variance (robot_noise_*) took it
python3 -c "
import json,sys; r=json.load(open('$T/result.json'))
cams=[c for c in r if 'covariance_scale' in c]
for c in cams: print('weighted', c['weighted'], 'status', c['status'], 'covariance_scale %.3g model %.3g robot_noise %.3g rad %.3g mm trend %.2g factor %.3g' % (c['covariance_scale'], c['covariance_scale_model'], c['robot_noise_rotation_rad'], c['robot_noise_translation_mm'], c['covariance_trend'], c['covariance_factor']))
ok = len(cams) == 2 and all(c['weighted'] and c['status'] == 'ok' for c in cams)
ok = ok and any(c['covariance_scale'] > 1.5 and c['robot_noise_translation_mm'] > 0 for c in cams)
sys.exit(0 if ok else 1)"
# interpolate pairing on the same log: ~60 samples per stop, each with that stop's robot
# error, so the samples are not independent; docs/lib/refine.md "Repeated robot poses" widens the
# sigmas for it (weighted: 0.016 / 0.058 mm error at sigma 0.039 / 0.096 mm, before 0.015 /
# 0.024; unweighted ca_2 still 0.113 mm at sigma 0.049: docs/diagnosis.md says why); settle
# pairing above is the right mode for a robot that stops at stations
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$EX/mdqd.yaml" \
    --pairing interpolate --result "$T/result_i.json" --quiet \
    --publish-url "file://$T/out_i.lcmlog?mode=w"
python3 "$HERE/mdqd_check.py" "$T/result_i.json" "$T/truth.json" 1.0 0.2 --allow-weak
# the published estimate between judges keeps the judged subset's rho (calib.c full_repeat):
# its last sigmas within 2x of --result's (a bug read rho back from the fields it had just
# overwritten and took rho = 1 after the first publish: 1.7x and 4.9x unweighted)
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$EX/mdqd.yaml" \
    --pairing interpolate --no-pose-covariance --result "$T/result_u.json" --quiet \
    --publish-url "file://$T/out_u.lcmlog?mode=w"
for v in i u; do
    "$BIN/mdq-emit" --json "$T/out_$v.lcmlog" | python3 -c "
import json, sys
pub = {c['camera']: c for c in json.load(sys.stdin)['calibrations']}
res = json.load(open(sys.argv[1]))
res = res['calibrations'] if isinstance(res, dict) else res
for c in res:
    p = pub[c['camera']]
    for k in ('sigma_rotation_rad', 'sigma_translation_mm'):
        r = p[k] / c[k]
        print('%s %s published / result %.2f' % (c['camera'], k, r))
        assert 0.5 < r < 2.0, (c['camera'], k, r)
" "$T/result_$v.json"
done
# mdq-emit reads the published calibrations back
"$BIN/mdq-emit" "$T/out.lcmlog" > "$T/emit.txt"
cat "$T/emit.txt"
grep -q "^ca_1 (group 1, eye-to-hand): ok" "$T/emit.txt"
grep -q "^ca_2 (group 2, eye-to-hand): ok" "$T/emit.txt"
grep -q "^ca_1->ca_2" "$T/emit.txt"
"$BIN/mdq-emit" --json "$T/out.lcmlog" | python3 -c "
import json,sys; d=json.load(sys.stdin); assert len(d['calibrations'])==2, d
assert any(r['camera']=='ca_1->ca_2' for r in d['relations'])"
"$BIN/mdq-emit" --yaml "$T/out.lcmlog" | grep -q "camera: \"ca_2\""
# failures: non-zero exit with one line on stderr
for args in "--camera x:9:eye-to-hand" "--config /nonexistent.yaml" "--bogus" \
            "--camera ca_1:1:eye-to-hand --lcm-url file:///nonexistent.lcmlog"; do
    if "$BIN/mdqd" $args > /dev/null 2> "$T/err"; then echo "mdqd $args: exit 0"; exit 1; fi
    [ "$(wc -l < "$T/err")" -eq 1 ] || { echo "mdqd $args: not one line:"; cat "$T/err"; exit 1; }
done
# a log with nothing usable for the camera: exit 3, one line
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --camera cz:1:eye-to-hand --quiet 2> "$T/err" && exit 1
[ "$(wc -l < "$T/err")" -eq 1 ]
if "$BIN/mdq-emit" /nonexistent.lcmlog 2> "$T/err"; then exit 1; fi
[ "$(wc -l < "$T/err")" -eq 1 ]
echo "test_mdqd_replay: ok"
