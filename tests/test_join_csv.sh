#!/bin/sh
# scripts/join-csv: exit non-zero when under half the camera rows pair, refuse
# --by index when the row counts differ, one summary line instead of one line per row.
#   usage: test_join_csv.sh SRC_DIR
SRC=$1
J="$SRC/scripts/join-csv"
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
fail=0; ok() { :; }; bad() { echo "FAIL: $*"; fail=1; }
{ echo "stamp_us,robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz"
  for i in 0 1 2 3 4 5 6 7 8 9; do echo "$((i*100000+1000000)),$i,0,0,1,0,0,0"; done; } > "$W/robot.csv"
# camera stamps 7 ms after the robot's: nothing equal
{ echo "stamp_us,cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz"
  for i in 0 1 2 3 4 5 6 7 8 9; do echo "$((i*100000+1007000)),$i,0,0,1,0,0,0"; done; } > "$W/cam.csv"
python3 "$J" "$W/robot.csv" "$W/cam.csv" -o "$W/p.csv" 2> "$W/err"; rc=$?
[ $rc -ne 0 ] && ok || bad "0 of 10 paired at --tolerance-us 0 but exit 0"
[ "$(wc -l < "$W/err")" -le 7 ] || bad "stderr has $(wc -l < "$W/err") lines"
grep -q "0 of 10 camera rows paired" "$W/err" || bad "no summary: $(tail -1 "$W/err")"
python3 "$J" --tolerance-us 10000 "$W/robot.csv" "$W/cam.csv" -o "$W/p.csv" 2> "$W/err" \
    && [ "$(wc -l < "$W/p.csv")" -eq 11 ] || bad "tolerance 10 ms: $(cat "$W/err")"
# 4 of 10 within tolerance: under half -> non-zero
{ echo "stamp_us,cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz"
  for i in 0 1 2 3; do echo "$((i*100000+1000000)),$i,0,0,1,0,0,0"; done
  for i in 4 5 6 7 8 9; do echo "$((i*100000+1050000)),$i,0,0,1,0,0,0"; done; } > "$W/cam4.csv"
python3 "$J" "$W/robot.csv" "$W/cam4.csv" -o "$W/p.csv" 2> "$W/err" && bad "4 of 10 paired but exit 0"
# --by index with one image missing: refused
sed '5d' "$W/cam.csv" > "$W/cam9.csv"
python3 "$J" --by index "$W/robot.csv" "$W/cam9.csv" -o "$W/p.csv" 2> "$W/err" \
    && bad "--by index with 10 robot rows and 9 camera rows exited 0"
grep -q "10 robot rows but 9 camera rows" "$W/err" || bad "--by index: $(cat "$W/err")"
python3 "$J" --by index "$W/robot.csv" "$W/cam.csv" -o "$W/p.csv" || bad "--by index equal counts"
[ $fail -eq 0 ] && echo "test_join_csv: ok"
exit $fail
