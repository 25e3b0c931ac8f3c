#!/bin/sh
# The bad-input catalogue (docs/bad-inputs.md) for the command-line programs: each bad file
# exits with its documented code and ONE line on stderr, and prints nothing on stdout.
#   usage: test_badinput_cli.sh BIN_DIR EXAMPLES_DIR
set -eu
BIN=$(cd "$1" && pwd); EX=$(cd "$2" && pwd); T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
H="robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz,cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz"
G1="600,0,400,1,0,0,0,10,20,500,1,0,0,0"
G2="610,5,420,0.9950042,0.0998334,0,0,12,25,480,0.9950042,0,0.0998334,0"
G3="590,-5,380,0.9950042,0,0,0.0998334,8,15,520,0.9800666,0.1986693,0,0"
fails=0
# expect NAME EXIT PATTERN CMD...: exit code, one stderr line matching PATTERN, empty stdout
expect() {
    name=$1 want=$2 pat=$3; shift 3
    set +e; "$@" > "$T/out" 2> "$T/err"; rc=$?; set -e
    lines=$(wc -l < "$T/err")
    if [ "$rc" != "$want" ] || [ "$lines" != 1 ] || [ -s "$T/out" ] || ! grep -qE "$pat" "$T/err"; then
        echo "FAIL $name: exit $rc (want $want), $lines stderr lines, stdout $(wc -c < "$T/out") bytes:"
        cat "$T/err"; fails=$((fails + 1))
    else
        echo "ok   $name: $(cat "$T/err")"
    fi
}
csv() { printf '%s\n' "$@" > "$T/in.csv"; }
# expect_json NAME EXIT PATTERN STATUS CMD...: as expect, but read input that gives no X keeps
# its reason on stdout: the JSON result with STATUS and no transform
expect_json() {
    name=$1 want=$2 pat=$3 status=$4; shift 4
    set +e; "$@" > "$T/out" 2> "$T/err"; rc=$?; set -e
    lines=$(wc -l < "$T/err")
    if [ "$rc" != "$want" ] || [ "$lines" != 1 ] || ! grep -qE "$pat" "$T/err" ||
       ! python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); sys.exit(0 if d["status"] == sys.argv[2] and d["dual_quaternion"] is None else 1)' "$T/out" "$status" 2>/dev/null; then
        echo "FAIL $name: exit $rc (want $want), $lines stderr lines, stdout $(head -c 200 "$T/out"):"
        cat "$T/err"; fails=$((fails + 1))
    else
        echo "ok   $name: $(cat "$T/err") (stdout: the $status JSON)"
    fi
}
caljson() { expect_json "$1" 1 "$2" "$3" "$BIN/mdq-calibrate" --input "$T/in.csv"; }
cal() { expect "$1" 1 "$2" "$BIN/mdq-calibrate" --input "$T/in.csv"; }

: > "$T/in.csv";                     cal csv_empty "empty file"
printf '\n# only a comment\n\n' > "$T/in.csv"; cal csv_blank_comment "empty file"
csv "$H";                            caljson csv_header_only "too few samples" too-few
csv "$H" "$G1" "$G2" "600,0,400,1,0";  cal csv_truncated_row ":4: .*fields"
printf '%s\n%s\n%s' "$H" "$G1" "610,5,420,0.99" > "$T/in.csv"; cal csv_truncated_no_newline ":3: .*fields"
csv "$H" "$G1" "$G2" "nan,0,400,1,0,0,0,10,20,500,1,0,0,0"; cal csv_nan ":4: .*not finite"
csv "$H" "$G1" "inf,0,400,1,0,0,0,10,20,500,1,0,0,0";       cal csv_inf ":3: .*not finite"
csv "$H" "$G1" "1e400,0,400,1,0,0,0,10,20,500,1,0,0,0";     cal csv_overflow ":3: .*overflows"
csv "$H" "$G1" "$G2" "$G3" "1e300,0,400,1,0,0,0,10,20,500,1,0,0,0"; cal csv_huge ":5: sample rejected: .*NaN or Inf"
csv "$H" "$G1" "600,0,400,0.5,0,0,0,10,20,500,1,0,0,0";     cal csv_not_unit ":3: robot pose: .*unit"
csv "$H" "$G1" "600,0,400,0,0,0,0,10,20,500,1,0,0,0";       cal csv_zero_quaternion ":3: robot pose: .*"
# a denormal is a number, not a parse error: the same outcome as the exact 0 it stands for
csv "$H" "$G1" "$G2" "$G3"
set +e; "$BIN/mdq-calibrate" --input "$T/in.csv" > "$T/zero.out" 2>&1; rc0=$?; set -e
csv "$H" "$G1" "$G2" "590,-5,380,0.9950042,0,0,0.0998334,8,15,520,0.9800666,0.1986693,1e-310,4.9e-324"
set +e; "$BIN/mdq-calibrate" --input "$T/in.csv" > "$T/denormal.out" 2>&1; rc1=$?; set -e
if [ "$rc0" = "$rc1" ] && cmp -s "$T/zero.out" "$T/denormal.out"; then
    echo "ok   csv_denormal: parsed as numbers, the same outcome as with 0 (exit $rc1)"
else echo "FAIL csv_denormal: differs from the same rows with 0"; fails=$((fails + 1)); fi
csv "$H" "$G1" "600,0,400,1,0,0,0,10,20,500,0.7,0,0,0";     cal csv_cam_not_unit ":3: camera pose: .*unit"
csv "$H" "$G1" "$G1" "$G1" "$G1" "$G1";                     caljson csv_duplicated_rows "degenerate" degenerate
csv "$H" "$G1" "600,0,400,1,0,0,0,10,20,500,1,0,0,0x";      cal csv_trailing_text ":3: .*not a number"
head -c 3000 /dev/urandom > "$T/in.csv" 2>/dev/null || true
printf '\001\002\377' >> "$T/in.csv"
set +e; "$BIN/mdq-calibrate" --input "$T/in.csv" > "$T/out" 2> "$T/err"; rc=$?; set -e
if [ "$rc" = 1 ] && [ "$(wc -l < "$T/err")" = 1 ] && [ ! -s "$T/out" ]; then echo "ok   csv_binary_garbage: exit 1, one line"
else echo "FAIL csv_binary_garbage: exit $rc"; cat "$T/err"; fails=$((fails + 1)); fi

# mdqd: bad files it is given (config, intrinsics, board), a log that is empty or cut
: > "$T/empty.yaml"
expect mdqd_config_empty 2 "empty.yaml" "$BIN/mdqd" --config "$T/empty.yaml" --lcm-url memq://
printf '%%YAML:1.0\n---\ncameras:\n  - name: ca_1\n    group: 1\n    intrinsics: %s\n    board: %s\n' \
    "$T/empty.yaml" "$EX/sim_board.yaml" > "$T/cfg1.yaml"
expect mdqd_intrinsics_empty 2 "empty.yaml" "$BIN/mdqd" --config "$T/cfg1.yaml" --lcm-url memq://
head -c 60 "$EX/sim_board.yaml" > "$T/board_cut.yaml"
printf '%%YAML:1.0\n---\ncameras:\n  - name: ca_1\n    group: 1\n    intrinsics: %s\n    board: %s\n' \
    "$EX/sim_camera.yaml" "$T/board_cut.yaml" > "$T/cfg2.yaml"
expect mdqd_board_truncated 2 "board_cut.yaml" "$BIN/mdqd" --config "$T/cfg2.yaml" --lcm-url memq://
sed 's/rows: 1$/rows: 99999999/' "$EX/sim_camera.yaml" > "$T/cam_huge.yaml"
printf '%%YAML:1.0\n---\ncameras:\n  - name: ca_1\n    group: 1\n    intrinsics: %s\n    board: %s\n' \
    "$T/cam_huge.yaml" "$EX/sim_board.yaml" > "$T/cfg3.yaml"
expect mdqd_intrinsics_huge_matrix 2 "distortion_coefficients" "$BIN/mdqd" --config "$T/cfg3.yaml" --lcm-url memq://
printf '%%YAML:1.0\n---\ngroups:\n  - group: 1\n    tool: 300\ncameras:\n  - name: ca_1\n    group: 1\n' \
    > "$T/cfg4.yaml"
expect mdqd_config_tool_range 2 "cfg4.yaml: groups: tool must be" "$BIN/mdqd" --config "$T/cfg4.yaml" --lcm-url memq://
# a typo in a config file is an error naming the closest key, never silently ignored
sed 's/^settle_window_ms/settle_windw_ms/' "$EX/mdqd.yaml" > "$T/cfg5.yaml"
expect mdqd_config_typo 2 "cfg5.yaml: settle_windw_ms: unknown key; did you mean settle_window_ms\?" \
    "$BIN/mdqd" --config "$T/cfg5.yaml" --lcm-url memq://
sed 's/^    tool: 0/    tol: 0/' "$EX/mdqd.yaml" > "$T/cfg6.yaml"
expect mdqd_config_group_typo 2 "cfg6.yaml: groups: tol: unknown key; did you mean tool\?" \
    "$BIN/mdqd" --config "$T/cfg6.yaml" --lcm-url memq://
sed 's/^    setup: eye-to-hand/    setpu: eye-to-hand/' "$EX/mdqd.yaml" > "$T/cfg7.yaml"
expect mdqd_config_camera_typo 2 "cameras: setpu: unknown key; did you mean setup\?" \
    "$BIN/mdqd" --config "$T/cfg7.yaml" --lcm-url memq://
sed 's/^layout: kalibr/layuot: kalibr/' "$EX/board_kalibr_a4.yaml" > "$T/board_typo.yaml"
expect board_typo 1 "board_typo.yaml: line 11: layuot: unknown key; did you mean layout\?" \
    "$BIN/mdq-board" --board "$T/board_typo.yaml" --png "$T/b.png"
sed 's/^tagSpacing: 0.3/tagSpacing: 0.012/' "$EX/board_6x6.yaml" > "$T/board_gap.yaml"
expect board_spacing_in_metres 1 "tagSpacing 0.012 is not a plausible ratio" \
    "$BIN/mdq-board" --board "$T/board_gap.yaml" --png "$T/b.png"
sed 's/^image_width/image_widht/' "$EX/camera_1280x720.yaml" > "$T/cam_typo.yaml"
expect intrinsics_typo 1 "image_widht: unknown key; did you mean image_width\?" \
    "$BIN/mdq-detect" --intrinsics "$T/cam_typo.yaml" --board "$EX/board_6x6.yaml" \
    --csv "$T/c.csv" "$EX/station_images/1000000.jpg"
expect mdqd_tool_flag 2 "mdqd: --tool 1:x: tool must be" "$BIN/mdqd" --camera ca_1:1:eye-to-hand --tool 1:x --lcm-url memq://
: > "$T/empty.lcmlog"
expect mdqd_log_empty 3 "not calibrated" "$BIN/mdqd" --camera ca_1:1:eye-to-hand --quiet \
    --lcm-url "file://$T/empty.lcmlog"
"$BIN/mdq-sim" --out "$T/sim.lcmlog" --truth "$T/truth.json" --board "$EX/sim_board.yaml" \
    --intrinsics "$EX/sim_camera.yaml" --seed 4 --stations 4 2>/dev/null
head -c 3001 "$T/sim.lcmlog" > "$T/cut.lcmlog"
expect mdqd_log_truncated 3 "not calibrated" "$BIN/mdqd" --config "$EX/mdqd.yaml" --quiet \
    --lcm-url "file://$T/cut.lcmlog"
[ "$fails" = 0 ] || { echo "test_badinput_cli: $fails failed"; exit 1; }
echo "test_badinput_cli: ok"
