#!/bin/sh
# Four-axis, what mdqd publishes beside calibration_t and what mdq-emit shows of it:
# mdq-sim --robot scara (axis tilted 12 deg) replayed through mdqd (ca_1 `dof: 4`, without and
# with `fix_axis`; ca_2 four-axis by detection). Checks: calibration_axis_t read back by
# mdq-emit (--json: dof, rotation_axis within 0.05 deg of the truth, fixed_by, X's along-axis
# component = the fix; --yaml, text and --format ros2 carry the same), and the guidance of a
# four-axis cell only turns the tool about its rotation axis (never about base x / y) with
# the observable part's sigma. A six-axis log publishes no calibration_axis_t and prints no
# four-axis member or line. An eye-in-hand cell with touch_mm (scripts/gen-four-axis) publishes
# fixed_by "touch" and its check.
#   test_mdqd_4dof_axis.sh BIN_DIR EXAMPLES_DIR
set -eu
BIN=$1 EX=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
sim() {
    "$BIN/mdq-sim" "$@" --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
        --seed 5 >/dev/null
}
sim --robot scara --axis-tilt-deg 12 --stations 15 --out "$T/sim.lcmlog" --truth "$T/truth.json"
sim --stations 12 --out "$T/six.lcmlog" --truth "$T/six_truth.json"
cp "$EX/sim_board.yaml" "$EX/sim_camera.yaml" "$T/"
X1=$(python3 -c "import json; print(json.load(open('$T/truth.json'))['cameras'][0]['x_along_rotation_axis_mm'])")
config() {
    awk -v extra="$1" '{ print } /^  - name: ca_1$/ { print "    dof: 4"; if (extra != "") print "    " extra }' \
        "$EX/mdqd.yaml" >"$2"
    grep -q 'dof: 4' "$2" || fail "config not written"
}
run() { # CONFIG LOG NAME: mdqd's published log, then mdq-emit's outputs of it
    "$BIN/mdqd" --lcm-url "file://$2?speed=0" --config "$1" --quiet \
        --publish-url "file://$T/$3.out.lcmlog?mode=w" --result "$T/$3.json" 2>/dev/null || true
    for f in json yaml; do "$BIN/mdq-emit" --$f "$T/$3.out.lcmlog" >"$T/$3.emit.$f" || true; done
    "$BIN/mdq-emit" "$T/$3.out.lcmlog" >"$T/$3.emit.txt" || true
    "$BIN/mdq-emit" --format ros2 "$T/$3.out.lcmlog" >"$T/$3.emit.ros2" 2>/dev/null || true
}
config "" "$T/partial.yaml"
run "$T/partial.yaml" "$T/sim.lcmlog" partial
config "fix_axis: \"X=$X1\"" "$T/fixed.yaml"
run "$T/fixed.yaml" "$T/sim.lcmlog" fixed
run "$EX/mdqd.yaml" "$T/six.lcmlog" six

grep -q 'four-axis: rotation axis \[.*fixed by fix-axis' "$T/fixed.emit.txt" ||
    fail "text: no four-axis line with fix-axis: $(cat "$T/fixed.emit.txt")"
grep -q 'four-axis: rotation axis \[.*not fixed (a guess: partial)' "$T/partial.emit.txt" ||
    fail "text: no partial four-axis line"
grep -q 'turn the tool .* about the rotation axis' "$T/fixed.emit.txt" ||
    fail "text: the guidance does not turn the tool about the axis"
grep -q 'fixed_by: "fix-axis"' "$T/fixed.emit.yaml" && grep -q '^    dof: 4$' "$T/fixed.emit.yaml" ||
    fail "yaml: no four-axis members"
grep -q '^# mdq-emit camera ca_1 .*four-axis: rotation axis .*fixed by fix-axis' "$T/fixed.emit.ros2" ||
    fail "--format ros2: no four-axis note"
for f in easy_handeye easy_handeye2 urdf fs100 matrix; do # the note in every other format too
    "$BIN/mdq-emit" --format $f "$T/fixed.out.lcmlog" 2>/dev/null |
        grep -q 'four-axis: rotation axis .*fixed by fix-axis' || fail "--format $f: no four-axis note"
    if "$BIN/mdq-emit" --format $f "$T/six.out.lcmlog" 2>/dev/null | grep -q 'four-axis'; then
        fail "--format $f: a four-axis note on six-axis data"
    fi
done
grep -q MDQ_CALIBRATION_AXIS "$T/fixed.out.lcmlog" || fail "no MDQ_CALIBRATION_AXIS in the log"
if grep -q MDQ_CALIBRATION_AXIS "$T/six.out.lcmlog"; then fail "six-axis log has calibration_axis_t"; fi
if grep -q 'four-axis' "$T/six.emit.txt" "$T/six.emit.yaml"; then fail "six-axis: four-axis line"; fi

# A plan on the four-axis cell: from the last robot pose, stations turned 20 deg about base x
# (unreachable), about the rotation axis (reachable), about base y (unreachable): guidance
# names the reachable one; a plan of unreachable stations only: no next station ("none").
"$BIN/mdq-emit" --csv "$T/robot.csv" --group 1 "$T/sim.lcmlog" 2>/dev/null
python3 - "$T" <<'PY' || fail "plan stations not written"
import csv, json, math, sys
T = sys.argv[1]
a = json.load(open(T + '/truth.json'))['rotation_axis']
last = list(csv.DictReader(open(T + '/robot.csv')))[-1]
t = [float(last['robot_' + k]) for k in 'xyz']
q = [float(last['robot_q' + k]) for k in 'wxyz']
def qmul(p, r):
    return [p[0]*r[0]-p[1]*r[1]-p[2]*r[2]-p[3]*r[3], p[0]*r[1]+p[1]*r[0]+p[2]*r[3]-p[3]*r[2],
            p[0]*r[2]-p[1]*r[3]+p[2]*r[0]+p[3]*r[1], p[0]*r[3]+p[1]*r[2]-p[2]*r[1]+p[3]*r[0]]
def turned(axis, deg):  # base-frame rotation of the tool about axis at its own position
    h = math.radians(deg) / 2
    return qmul([math.cos(h)] + [math.sin(h) * x for x in axis], q)
def write(name, rows):
    with open(T + '/' + name, 'w') as f:
        f.write('station,robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz\n')
        for n, r in rows:
            f.write('%d,%.3f,%.3f,%.3f,%.12f,%.12f,%.12f,%.12f\n' % tuple([n] + t + r))
write('plan.csv', [(1, turned([1, 0, 0], 20)), (2, turned(a, 20)), (3, turned([0, 1, 0], 20))])
write('plan_off.csv', [(1, turned([1, 0, 0], 20)), (3, turned([0, 1, 0], 20))])
PY
for p in plan plan_off; do
    "$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$T/fixed.yaml" --quiet \
        --plan "ca_1:1=$T/$p.csv" --publish-url "file://$T/$p.out.lcmlog?mode=w" 2>/dev/null || true
    "$BIN/mdq-emit" --json "$T/$p.out.lcmlog" >"$T/$p.emit.json" 2>/dev/null || true
done

# Eye-in-hand with a touch (scripts/gen-four-axis streams through tests/make_pose_log): the
# touch fixes the height, its check is published, the guidance turns about the axis.
"$EX/../scripts/gen-four-axis" --setup eye-in-hand --n 20 --seed 4 --streams "$T" \
    --truth "$T/eih_truth.json" >/dev/null
"$BIN/make_pose_log" "$T/robot.csv" "$T/cam.csv" cam1 1 "$T/eih.lcmlog" >/dev/null
printf '%%YAML:1.0\n---\npairing: settle\ncameras:\n  - name: cam1\n    group: 1\n    setup: eye-in-hand\n    dof: 4\n    touch_mm: [420.3, 35, -310]\n' >"$T/eih.yaml"
"$BIN/mdqd" --config "$T/eih.yaml" --lcm-url "file://$T/eih.lcmlog?speed=0" --quiet \
    --publish-url "file://$T/eih.out.lcmlog?mode=w" 2>/dev/null || true
"$BIN/mdq-emit" --json "$T/eih.out.lcmlog" >"$T/eih.emit.json" 2>/dev/null || true

python3 - "$T" "$X1" <<'PY' || fail "four-axis members / guidance"
import json, math, sys
T, x1 = sys.argv[1], float(sys.argv[2])
axis = json.load(open(T + '/truth.json'))['rotation_axis']
ok = True
def check(what, cond):
    global ok
    print(('ok: ' if cond else 'FAIL: ') + what)
    ok = ok and cond
def deg(u, v):
    return math.degrees(math.acos(min(1.0, abs(sum(a * b for a, b in zip(u, v))))))
for name in ('partial', 'fixed'):
    r = json.load(open('%s/%s.emit.json' % (T, name)))
    cams = {c['camera']: c for c in r['calibrations']}
    for cam in ('ca_1', 'ca_2'):
        c = cams[cam]
        check('%s %s: dof 4, axis %.4f deg from the truth' % (name, cam, deg(c['rotation_axis'], axis)),
              c.get('dof') == 4 and deg(c['rotation_axis'], axis) < 0.05 and
              c['rotation_axis_sigma_deg'] > 0 and c['unobservable'] == 'X translation along rotation_axis')
    c = cams['ca_1']
    if name == 'fixed':
        check('fixed ca_1: ok, fixed_by fix-axis, X along the axis %.6f = %.6f' % (c['x_axis_component_mm'], x1),
              c['status'] == 'ok' and c['fixed_by'] == 'fix-axis' and
              c['fixed_component'] == 'X translation along rotation_axis' and
              abs(c['x_axis_component_mm'] - x1) < 1e-6 and c['fixed_sigma_mm'] == 0)
    else:
        check('partial ca_1: partial, fixed_by null', c['status'] == 'partial' and c['fixed_by'] is None)
    check('%s ca_2 (detected): not fixed' % name, cams['ca_2']['fixed_by'] is None)
    for g in r['guidance']:
        ax = g['rotate_axis']
        check('%s %s guidance: %s about %s (%.4f deg from the rotation axis), sigma %.3f mm' % (
              name, g['camera'], g['next_source'], ax, deg(ax, axis) if ax else -1,
              g['sigma_translation_mm']),
              g['next_source'] == 'around-current' and ax is not None and deg(ax, axis) < 0.05 and
              0 < g['sigma_translation_mm'] < 2.0)
for p, want in (('plan', 2), ('plan_off', None)):
    g = [g for g in json.load(open('%s/%s.emit.json' % (T, p)))['guidance'] if g['camera'] == 'ca_1'][0]
    ax = g['rotate_axis']
    if want:
        check('%s: next station %s (want %d), turn about %s' % (p, g['next_station'], want, ax),
              g['next_source'] == 'plan' and g['next_station'] == want and ax is not None and
              deg(ax, axis) < 0.05)
    else:
        check('%s: no reachable station left: %s' % (p, g['next_source']),
              g['next_source'] == 'none' and g['next_station'] is None and ax is None)
r = json.load(open(T + '/eih.emit.json'))
c, g = r['calibrations'][0], r['guidance'][0]
tr = json.load(open(T + '/eih_truth.json'))
check('eye-in-hand touch: %s, fixed_by %s, Y along the axis %s, check %.3f of sigma %.3f mm, '
      'X along the tool axis %.3f (truth %.3f)' % (c['status'], c['fixed_by'], c['fixed_value_mm'],
      c['touch_disagreement_mm'], c['touch_disagreement_sigma_mm'], c['x_axis_component_mm'],
      tr['x_axis_component_mm']),
      c['status'] == 'ok' and c['fixed_by'] == 'touch' and
      c['fixed_component'] == 'Y translation along rotation_axis' and c['fixed_value_mm'] == -310 and
      c['fixed_sigma_mm'] == 0.5 and 0 <= c['touch_disagreement_mm'] < 3 * c['touch_disagreement_sigma_mm'] and
      abs(c['x_axis_component_mm'] - tr['x_axis_component_mm']) < 3 * c['sigma_translation_mm'] and
      deg(c['tool_axis'], tr['tool_axis']) < 0.05)
check('eye-in-hand guidance: %s about %s, sigma %.3f mm (the 0.5 mm touch in it; X %.3f)' % (
      g['next_source'], g['rotate_axis'], g['sigma_translation_mm'], c['sigma_translation_mm']),
      g['next_source'] == 'around-current' and deg(g['rotate_axis'], tr['rotation_axis']) < 0.05 and
      0.5 <= g['sigma_translation_mm'] < 0.6)
r = json.load(open(T + '/six.emit.json'))
check('six-axis: no four-axis member', all('dof' not in c and 'rotation_axis' not in c
                                           for c in r['calibrations']) and r['calibrations'])
for g in r['guidance']:
    ax = g['rotate_axis']
    check('six-axis guidance about a base axis %s' % ax,
          ax is None or sorted(abs(a) for a in ax) == [0, 0, 1])
sys.exit(0 if ok else 1)
PY
echo "test_mdqd_4dof_axis: ok"
