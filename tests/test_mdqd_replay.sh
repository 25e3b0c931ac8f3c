#!/bin/sh
# Replay a simulated dual-arm log through mdqd with file://, check both cameras against the
# truth, publish into a log and read it back with mdq-emit; bad invocations fail in one line.
#   usage: test_mdqd_replay.sh BIN_DIR EXAMPLES_DIR
set -eu
BIN=$1; EX=$2; T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
HERE=$(cd "$(dirname "$0")" && pwd)
"$BIN/mdq-sim" --out "$T/sim.lcmlog" --truth "$T/truth.json" --board "$EX/sim_board.yaml" \
    --intrinsics "$EX/sim_camera.yaml" --seed 5 --stations 9 --running --clock-offset-us -35000
# --no-pose-covariance: mdq-sim adds a per-station robot error (0.02 mm, 0.002 deg) that the
# camera's pose covariances do not hold, so a weighted fit is rightly judged weak there
# (covariance_scale > 1; README "Pose covariances"); this test is about replay, pairing and publishing.
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$EX/mdqd.yaml" \
    --no-pose-covariance --publish-url "file://$T/out.lcmlog?mode=w" --result "$T/result.json"
python3 "$HERE/mdqd_check.py" "$T/result.json" "$T/truth.json" 0.5 0.1
python3 -c "
import json,sys; r=json.load(open('$T/result.json'))
o=r[0]['clock_offset_us']; print('estimated clock offset', o)
sys.exit(0 if abs(o+35000) < 5000 else 1)"
# interpolate pairing on the same log
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$EX/mdqd.yaml" \
    --no-pose-covariance --pairing interpolate --result "$T/result_i.json" --quiet
python3 "$HERE/mdqd_check.py" "$T/result_i.json" "$T/truth.json" 1.0 0.2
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
