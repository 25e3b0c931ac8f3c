#!/usr/bin/env bash
# Fault injection for mdqd's journal: the daemon restarts, recovers every fully
# written sample and ends with the same estimate as a clean run (dual quaternions equal).
#   1. SIGKILL at 20 seeded random points (journal sizes) during a paced replay
#   2. a full disk: the journal on a 4 KiB tmpfs (private mount namespace), then room again
#   3. a journal cut mid-record (torn tail)
#   usage: test_fault_injection.sh BIN_DIR EXAMPLES_DIR [RUNS]
set -euo pipefail
BIN=$(cd "$1" && pwd); EX=$(cd "$2" && pwd); RUNS=${3:-20}
HERE=$(cd "$(dirname "$0")" && pwd)
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
"$BIN/mdq-sim" --out "$T/sim.lcmlog" --truth "$T/truth.json" --board "$EX/sim_board.yaml" \
    --intrinsics "$EX/sim_camera.yaml" --seed 3 --stations 10 2>/dev/null
run() { # run JOURNAL_DIR RESULT [extra mdqd args]: replay the whole log as fast as it can
    local j=$1 r=$2; shift 2
    "$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog" --config "$EX/mdqd.yaml" --journal "$j" \
        --result "$r" "$@"
}
same() { # same A.json B.json LABEL: every camera's samples and dual quaternion equal
    python3 - "$1" "$2" "$3" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
assert len(a) == len(b), (len(a), len(b))
for x, y in zip(a, b):
    ok = x["samples"] == y["samples"] and x.get("dual_quaternion") == y.get("dual_quaternion") \
         and x["status"] == "ok" == y["status"]
    if not ok:
        sys.exit("%s: %s %s/%s samples, dq %s vs %s" % (sys.argv[3], x["camera"], x["samples"],
                 y["samples"], x.get("dual_quaternion"), y.get("dual_quaternion")))
PY
}
from_journal() { sed -n 's/.*accepted (\([0-9]*\) from the journal).*/\1/p' "$1"; }

mkdir "$T/clean"
run "$T/clean" "$T/clean.json" --quiet
N_CLEAN=$(python3 "$HERE/journal_records.py" "$T/clean/mdqd-journal.lcmlog")
echo "clean run: $N_CLEAN journaled samples"

# 1. SIGKILL at seeded random points of a replay paced at 10x (about 2 s): each run is killed
#    once its journal holds more than a random share (0..90 %) of the clean run's bytes,
#    polled (a fixed delay lands elsewhere, or before the daemon has started, under load)
CLEAN_BYTES=$(stat -c %s "$T/clean/mdqd-journal.lcmlog")
size() { if [ -e "$1" ]; then stat -c %s "$1"; else echo 0; fi; }
RANDOM=7
mid=0
for i in $(seq 1 "$RUNS"); do
    d="$T/kill$i"; mkdir "$d"
    J="$d/mdqd-journal.lcmlog"
    at=$(( (RANDOM * 32768 + RANDOM) % (CLEAN_BYTES * 9 / 10) ))
    "$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=10" --config "$EX/mdqd.yaml" \
        --journal "$d" --result "$d/never.json" --quiet &
    pid=$!
    end=$(($(date +%s) + 60))
    while [ "$(size "$J")" -le "$at" ] && kill -0 $pid 2>/dev/null; do
        [ "$(date +%s)" -lt "$end" ] ||
            { kill -KILL $pid; echo "FAIL run $i: journal at $(size "$J") of $at bytes after 60 s"; exit 1; }
        sleep 0.01
    done
    kill -KILL $pid 2>/dev/null || true
    wait $pid 2>/dev/null || true
    [ ! -e "$d/never.json" ] || { echo "FAIL run $i: killed daemon wrote a result"; exit 1; }
    n_written=0
    if [ -e "$J" ]; then # (killed before it opened its journal: nothing written)
        [ "$(stat -c %a "$J")" = 600 ] || { echo "FAIL run $i: journal mode $(stat -c %a "$J")"; exit 1; }
        n_written=$(python3 "$HERE/journal_records.py" "$J")
    fi
    [ "$n_written" -gt 0 ] && [ "$n_written" -lt "$N_CLEAN" ] && mid=$((mid + 1))
    run "$d" "$d/restarted.json" 2> "$d/err"
    n_replayed=$(from_journal "$d/err")
    [ "$n_replayed" = "$n_written" ] ||
        { echo "FAIL run $i: $n_written samples in the journal, $n_replayed replayed"; cat "$d/err"; exit 1; }
    same "$T/clean.json" "$d/restarted.json" "run $i (killed past journal byte $at)"
    echo "kill run $i: SIGKILL past journal byte $at of $CLEAN_BYTES, $n_written samples journaled, all replayed, estimate = clean"
done
[ "$mid" -ge $((RUNS / 2)) ] || { echo "FAIL: only $mid of $RUNS kills were mid-stream"; exit 1; }
echo "SIGKILL: $RUNS runs ($mid mid-stream) all end with the clean estimate"

# 2. a full disk: a 4 KiB tmpfs holds fewer records than the clean run writes
cat > "$T/full.sh" <<INNER
set -eu
mkdir -p "$T/disk"
mount -t tmpfs -o size=4k,mode=0700 tmpfs "$T/disk"
trap 'umount "$T/disk"' EXIT
rc=0
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog" --config "$EX/mdqd.yaml" --journal "$T/disk" \
    --result "$T/full.json" 2> "$T/full.err" || rc=\$?
cp "$T/disk/mdqd-journal.lcmlog" "$T/full.lcmlog"
echo \$rc > "$T/full.rc"
INNER
unshare -m sh "$T/full.sh" || { echo "FAIL: cannot mount a tmpfs in a private mount namespace"; exit 1; }
cat "$T/full.err"
grep -q "journal [0-9]" "$T/full.err" || { echo "FAIL: the full disk refused no sample"; exit 1; }
rc=$(cat "$T/full.rc"); [ "$rc" = 0 ] || [ "$rc" = 3 ] || { echo "FAIL: exit $rc on a full disk"; exit 1; }
n_full=$(python3 "$HERE/journal_records.py" "$T/full.lcmlog") # also: no torn record
size=$(stat -c %s "$T/full.lcmlog")
[ "$n_full" -gt 0 ] && [ "$n_full" -lt "$N_CLEAN" ] || { echo "FAIL: $n_full records on the full disk"; exit 1; }
mkdir "$T/room"; cp "$T/full.lcmlog" "$T/room/mdqd-journal.lcmlog"; chmod 600 "$T/room/mdqd-journal.lcmlog"
run "$T/room" "$T/room.json" 2> "$T/room.err"
[ "$(from_journal "$T/room.err")" = "$n_full" ] || { echo "FAIL: full-disk journal not replayed"; exit 1; }
same "$T/clean.json" "$T/room.json" "full disk"
echo "full disk: $n_full whole records ($size bytes, no torn record), refused samples counted; with room again the estimate = clean"

# 3. a journal cut mid-record
mkdir "$T/torn"; cp "$T/clean/mdqd-journal.lcmlog" "$T/torn/mdqd-journal.lcmlog"
full=$(stat -c %s "$T/torn/mdqd-journal.lcmlog")
truncate -s $((full / 2 + 37)) "$T/torn/mdqd-journal.lcmlog"
n_torn=$(python3 "$HERE/journal_records.py" "$T/torn/mdqd-journal.lcmlog")
run "$T/torn" "$T/torn.json" 2> "$T/torn.err"
grep -q "cutting a torn tail" "$T/torn.err" || { echo "FAIL: torn tail not reported"; cat "$T/torn.err"; exit 1; }
[ "$(from_journal "$T/torn.err")" = "$n_torn" ] || { echo "FAIL: torn journal: not every whole record replayed"; exit 1; }
same "$T/clean.json" "$T/torn.json" "torn journal"
echo "torn journal: cut at $((full / 2 + 37)) of $full bytes, $n_torn whole records replayed, estimate = clean"
echo "test_fault_injection: ok"
