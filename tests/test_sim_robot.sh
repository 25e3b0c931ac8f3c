#!/bin/sh
# mdq-sim --robot scara|delta [--axis-tilt-deg D]: every robot rotation in the log shares one
# axis, D from base z; --robot six (the default) does not; six-axis output unchanged by the
# new options; bad values refused with one line.
# --setup eye-in-hand (scara, delta only) shares the one axis and writes its own truth fields.
#   test_sim_robot.sh BIN_DIR EXAMPLES_DIR
set -eu
BIN=$1 EX=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
sim() { "$BIN/mdq-sim" --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" "$@"; }
fail() { echo "FAIL: $*"; exit 1; }

sim --out "$T/six.lcmlog" --truth "$T/six.json" --seed 3 --stations 8 2>/dev/null
"$BIN/test_sim_axis" "$T/six.lcmlog" six || fail "six-axis rotations share one axis"
sim --robot six --out "$T/six2.lcmlog" --truth "$T/six2.json" --seed 3 --stations 8 2>/dev/null
cmp -s "$T/six.lcmlog" "$T/six2.lcmlog" || fail "--robot six differs from the default"
cmp -s "$T/six.json" "$T/six2.json" || fail "--robot six truth differs from the default"

for robot in scara delta; do
    for tilt in 0 12; do
        sim --robot $robot --axis-tilt-deg $tilt --out "$T/$robot.lcmlog" --truth "$T/$robot.json" \
            --seed 5 --stations 15 2>"$T/err" || { cat "$T/err"; fail "$robot tilt $tilt: exit"; }
        echo "$robot tilt $tilt:"
        "$BIN/test_sim_axis" "$T/$robot.lcmlog" $tilt || fail "$robot tilt $tilt: axis"
        grep -q "\"robot\": \"$robot\"" "$T/$robot.json" || fail "$robot: truth has no robot"
        grep -q '"x_along_rotation_axis_mm"' "$T/$robot.json" || fail "$robot: no axis component"
    done
done
# eye-in-hand (the camera on the flange, the board in the cell): the same one axis; the truth
# names the eye-in-hand components and the board's origin in the base frame
for robot in scara delta; do
    sim --robot $robot --setup eye-in-hand --axis-tilt-deg 12 --out "$T/eih.lcmlog" \
        --truth "$T/eih.json" --seed 5 --stations 15 2>"$T/err" || { cat "$T/err"; fail "$robot eih: exit"; }
    echo "$robot eye-in-hand tilt 12:"
    "$BIN/test_sim_axis" "$T/eih.lcmlog" 12 || fail "$robot eye-in-hand: axis"
    for key in '"setup": "eye-in-hand"' '"x_along_tool_axis_mm"' '"y_along_rotation_axis_mm"' \
               '"target_origin_mm"' '"T_ee_cam"' '"T_robot_target"'; do
        [ "$(grep -c "$key" "$T/eih.json")" -eq 2 ] || fail "$robot eye-in-hand truth: $key"
    done
    # every camera frame sees its board (the log holds the detections of both cameras)
    n=$(grep -o '[0-9]* messages' "$T/err" | cut -d' ' -f1)
    sim --robot $robot --axis-tilt-deg 12 --out "$T/eth.lcmlog" --truth "$T/eth.json" --seed 5 \
        --stations 15 2>"$T/err2"
    grep -q " $n messages" "$T/err2" || { cat "$T/err" "$T/err2"; fail "$robot eye-in-hand: frames"; }
done
sim --robot scara --setup eye-to-hand --out "$T/s2.lcmlog" --truth "$T/s2.json" --seed 5 2>/dev/null
sim --robot scara --out "$T/s1.lcmlog" --truth "$T/s1.json" --seed 5 2>/dev/null
cmp -s "$T/s1.lcmlog" "$T/s2.lcmlog" || fail "--setup eye-to-hand differs from the default"

# the truth's axis is the tilted one, signed with its largest component positive
grep -q '"rotation_axis": \[0, -0.2079' "$T/delta.json" || {
    grep rotation_axis "$T/delta.json"; fail "truth rotation_axis"; }
# delta: the faster defaults make a shorter run
sim --robot delta --out "$T/d.lcmlog" --truth "$T/d.json" --stations 10 2>"$T/err"
grep -q ' 9.5 s, 10 stations' "$T/err" || { cat "$T/err"; fail "delta duration"; }

# refusals: one line, exit 2, nothing written
for bad in "--robot hexapod" "--axis-tilt-deg 5" "--robot scara --axis-tilt-deg 70" \
           "--robot scara --axis-tilt-deg x" "--setup eye-in-hand" "--robot six --setup eye-in-hand" \
           "--robot scara --setup hand"; do
    rm -f "$T/bad.lcmlog"
    if sim $bad --out "$T/bad.lcmlog" --truth "$T/bad.json" 2>"$T/err"; then fail "$bad accepted"; fi
    [ "$(wc -l <"$T/err")" -eq 1 ] || { cat "$T/err"; fail "$bad: not one line"; }
    [ ! -e "$T/bad.lcmlog" ] || fail "$bad: wrote a log"
    cat "$T/err"
done
echo "test_sim_robot: ok"
