#!/bin/sh
# Nothing accepted is lost: SIGKILL mdqd mid-stream, restart it on its journal with the same
# stream, and get bit-for-bit the same final estimate as an uninterrupted run.
#   usage: test_mdqd_journal.sh BIN_DIR EXAMPLES_DIR
set -eu
BIN=$1; EX=$2; T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
"$BIN/mdq-sim" --out "$T/sim.lcmlog" --truth "$T/truth.json" --board "$EX/sim_board.yaml" \
    --intrinsics "$EX/sim_camera.yaml" --seed 3 --stations 10 2>/dev/null
mkdir "$T/clean" "$T/killed"
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$EX/mdqd.yaml" \
    --journal "$T/clean" --result "$T/clean.json" --quiet
N_CLEAN=$(wc -c < "$T/clean/mdqd-journal.lcmlog")
# the same log at 10x real time (2 s), killed once half the clean run's journal is written
# (polled, not a fixed time: on a loaded machine the daemon may take a while to start)
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=10" --config "$EX/mdqd.yaml" \
    --journal "$T/killed" --result "$T/never.json" --quiet &
PID=$!
J="$T/killed/mdqd-journal.lcmlog"
size() { if [ -e "$1" ]; then wc -c < "$1"; else echo 0; fi; }
end=$(($(date +%s) + 60))
while [ "$(size "$J")" -lt $((N_CLEAN / 2)) ]; do
    kill -0 $PID 2>/dev/null || { echo "mdqd ended before half its journal was written"; exit 1; }
    [ "$(date +%s)" -lt "$end" ] || { echo "journal not half written after 60 s"; kill -KILL $PID; exit 1; }
    sleep 0.02
done
kill -KILL $PID
wait $PID 2>/dev/null || true
[ ! -e "$T/never.json" ] || { echo "killed daemon wrote a result"; exit 1; }
[ "$(stat -c %a "$J")" = 600 ] || { echo "journal mode $(stat -c %a "$J"), want 600"; exit 1; }
N_KILLED=$(python3 -c "import os; print(os.path.getsize('$J'))")
echo "journal after SIGKILL: $N_KILLED bytes (clean run: $N_CLEAN bytes)"
[ "$N_KILLED" -gt 0 ] && [ "$N_KILLED" -lt "$N_CLEAN" ] || { echo "kill was not mid-stream"; exit 1; }
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$EX/mdqd.yaml" \
    --journal "$T/killed" --result "$T/restarted.json"
python3 - "$T/clean.json" "$T/restarted.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
for x, y in zip(a, b):
    print(x["camera"], x["samples"], y["samples"], x["dual_quaternion"] == y["dual_quaternion"])
    assert x["samples"] == y["samples"] and x["dual_quaternion"] == y["dual_quaternion"], (x, y)
PY
echo "test_mdqd_journal: ok"
