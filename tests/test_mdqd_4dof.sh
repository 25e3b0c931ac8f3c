#!/bin/sh
# End to end, four-axis: mdq-sim --robot scara (or ROBOT; axis tilted 12 deg) into a file://
# log, replayed through mdqd with a camera entry `dof: 4`: without a measurement the published
# status is partial; with a measurement from the truth it is ok and X is within 3 of its
# sigmas of the truth. Eye-to-hand (the default): `fix_axis: "X=<truth>"` (X's translation along the rotation
# axis). Eye-in-hand (mdq-sim --setup eye-in-hand: the camera on the flange, the board fixed in
# the cell): `fix_axis: "X=<truth>"` (X's along the tool axis), and `touch_mm` (the board's
# origin in the base frame from the truth, each coordinate off by N(0, 0.3 mm), seeded, with
# touch_sigma_mm: 0.3).
#   test_mdqd_4dof.sh BIN_DIR EXAMPLES_DIR [eye-to-hand|eye-in-hand [scara|delta]]
set -eu
BIN=$1 EX=$2 SETUP=${3:-eye-to-hand} ROBOT=${4:-scara}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$BIN/mdq-sim" --robot "$ROBOT" --axis-tilt-deg 12 --setup "$SETUP" --out "$T/sim.lcmlog" \
    --truth "$T/truth.json" --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
    --seed 5 --stations 15
cp "$EX/sim_board.yaml" "$EX/sim_camera.yaml" "$T/"
# the truth's measurements of camera ca_1: "X1 TOUCH" (TOUCH: x,y,z with noise; eye-in-hand)
set -- $(python3 - "$T/truth.json" <<'PY'
import json, random, sys
c = json.load(open(sys.argv[1]))['cameras'][0]
if c['setup'] == 'eye-to-hand':
    print(repr(c['x_along_rotation_axis_mm']))
else:
    rng = random.Random(5)
    print(repr(c['x_along_tool_axis_mm']),
          ','.join(repr(v + rng.gauss(0, 0.3)) for v in c['target_origin_mm']))
PY
)
X1=$1 TOUCH=${2:-}
# the example config for $SETUP with `dof: 4` (and a measurement) in camera ca_1's entry
config() {
    awk -v extra="$1" '{ print } /^  - name: ca_1$/ { print "    dof: 4"; if (extra != "") print "    " extra }' \
        "$EX/mdqd.yaml" | sed "s/setup: eye-to-hand/setup: $SETUP/" >"$2"
    grep -q 'dof: 4' "$2" || fail "config not written"
}
run() {
    "$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$1" --quiet \
        --publish-url "file://$T/$2.out.lcmlog?mode=w" --result "$T/$2.json" || true
    "$BIN/mdq-emit" --json "$T/$2.out.lcmlog" >"$T/$2.emit.json" || true
}
config "" "$T/partial.yaml"
run "$T/partial.yaml" partial
config "fix_axis: \"X=$X1\"" "$T/fixed.yaml"
run "$T/fixed.yaml" fixed
CASES="partial fixed"
if [ -n "$TOUCH" ]; then
    config "touch_mm: [$TOUCH]
    touch_sigma_mm: 0.3" "$T/touch.yaml"
    run "$T/touch.yaml" touch
    CASES="$CASES touch"
fi
python3 - "$T" $CASES <<'PY' || fail "$ROBOT, $SETUP: statuses / X"
import json, math, sys
T, cases = sys.argv[1], sys.argv[2:]
truth = json.load(open(T + '/truth.json'))['cameras'][0]
truth = truth.get('T_robot_cam') or truth['T_ee_cam']
def cam(path):
    r = json.load(open(path))
    r = r if isinstance(r, list) else r.get('calibrations', r)
    return [c for c in r if c.get('camera') == 'ca_1'][-1]
want = {'partial': ('partial', None), 'fixed': ('ok', 'fix-axis'), 'touch': ('ok', 'touch')}
ok = True
for name in cases:
    for path in (T + '/' + name + '.json', T + '/' + name + '.emit.json'):
        c = cam(path)
        print('%s: %s: status %s: %s' % (name, path.split('/')[-1], c.get('status'), c.get('message', '')))
        ok = ok and c.get('status') == want[name][0]
    c = cam(T + '/' + name + '.json')
    ok = ok and c.get('dof') == 4 and c.get('fixed_by') == want[name][1]
    if name == 'partial':
        continue
    e_mm = math.dist(c['translation_mm'], truth['translation_mm'])
    q, r = c['rotation_quaternion'], truth['rotation_quaternion']
    e_rad = 2 * math.acos(min(1.0, abs(sum(a * b for a, b in zip(q, r)))))
    print('%s: X error %.3f mm (sigma %.3f), %.5f rad (sigma %.5f)%s' % (
        name, e_mm, c['sigma_translation_mm'], e_rad, c['sigma_rotation_rad'],
        '; touch disagreement %.3f mm (sigma %.3f)' % (c['touch_disagreement_mm'],
        c['touch_disagreement_sigma_mm']) if name == 'touch' else ''))
    ok = ok and e_mm <= 3 * c['sigma_translation_mm'] and e_rad <= 3 * c['sigma_rotation_rad']
sys.exit(0 if ok else 1)
PY
echo "test_mdqd_4dof ($ROBOT, $SETUP): ok"
