#!/bin/sh
# Journal sessions: mdqd says on its first stderr line what it resumes (sample
# count, date, session), --new-session archives the old journal (kept, renamed, 0600) and
# starts empty with the next session number, a missing journal directory is created 0700,
# a journal from before sessions loads as session 1, and mdq-emit prints the session.
#   usage: test_mdqd_session.sh BIN_DIR EXAMPLES_DIR
set -eu
BIN=$1; EX=$2; HERE=$(cd "$(dirname "$0")" && pwd)
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export TZ=UTC
fail() { echo "FAIL: $*"; exit 1; }
"$BIN/mdq-sim" --out "$T/sim.lcmlog" --truth "$T/truth.json" --board "$EX/sim_board.yaml" \
    --intrinsics "$EX/sim_camera.yaml" --seed 3 --stations 6 2>/dev/null
run() { # run JOURNAL_DIR ERRFILE [extra args]
    j=$1; e=$2; shift 2
    "$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog" --config "$EX/mdqd.yaml" --journal "$j" \
        --result "$T/result.json" "$@" 2> "$e" || { cat "$e"; fail "mdqd exited $?"; }
}
from_journal() { sed -n 's/.*accepted (\([0-9]*\) from the journal).*/\1/p' "$1"; }
samples() { python3 "$HERE/journal_records.py" "$1"; }
J=$T/cell/journal/mdqd-journal.lcmlog

# 1. a missing journal directory (two levels) is created with mode 0700
run "$T/cell/journal" "$T/e1"
[ -d "$T/cell/journal" ] || fail "journal directory not created"
[ "$(stat -c %a "$T/cell/journal")" = 700 ] || fail "journal dir mode $(stat -c %a "$T/cell/journal")"
head -n 1 "$T/e1" | grep -q "^mdqd: new session 1 " || { cat "$T/e1"; fail "first line: $(head -n 1 "$T/e1")"; }
N=$(samples "$J")
[ "$N" -gt 3 ] || fail "only $N samples journaled"
echo "1. created $T/cell/journal (0700); $(head -n 1 "$T/e1")"

# 2. restart on it: the first line says what is resumed
run "$T/cell/journal" "$T/e2"
TODAY=$(date +%Y-%m-%d)
head -n 1 "$T/e2" | grep -q "^mdqd: resuming $N samples recorded $TODAY [0-2][0-9]:[0-5][0-9] (session 1)" ||
    { cat "$T/e2"; fail "first line: $(head -n 1 "$T/e2")"; }
[ "$(from_journal "$T/e2")" = "$N" ] || fail "replayed $(from_journal "$T/e2"), want $N"
echo "2. $(head -n 1 "$T/e2")"

# 3. --new-session: the old journal is kept (renamed, same bytes, 0600), the new one is empty
cp "$J" "$T/old.lcmlog"
run "$T/cell/journal" "$T/e3" --new-session
A=$T/cell/journal/mdqd-journal.session-1.lcmlog
[ -f "$A" ] || { ls -l "$T/cell/journal"; fail "no archive $A"; }
cmp -s "$A" "$T/old.lcmlog" || fail "archive differs from the old journal"
[ "$(stat -c %a "$A")" = 600 ] || fail "archive mode $(stat -c %a "$A")"
[ "$(from_journal "$T/e3")" = 0 ] || fail "new session replayed $(from_journal "$T/e3") samples"
head -n 1 "$T/e3" | grep -q "^mdqd: new session 2 .*$N samples of session 1 archived" ||
    { cat "$T/e3"; fail "first line: $(head -n 1 "$T/e3")"; }
[ "$(stat -c %a "$J")" = 600 ] || fail "new journal mode $(stat -c %a "$J")"
[ "$(samples "$J")" = "$N" ] || fail "new session journaled $(samples "$J"), want $N"
echo "3. $(head -n 1 "$T/e3")"
# and once more: session 3, the archive of session 2 beside the first one
run "$T/cell/journal" "$T/e3b" --new-session
[ -f "$T/cell/journal/mdqd-journal.session-2.lcmlog" ] && [ -f "$A" ] || fail "archives: $(ls "$T/cell/journal")"
run "$T/cell/journal" "$T/e3c"
head -n 1 "$T/e3c" | grep -q "^mdqd: resuming $N samples recorded .* (session 3)" ||
    { cat "$T/e3c"; fail "first line: $(head -n 1 "$T/e3c")"; }
echo "   $(head -n 1 "$T/e3c")"

# 4. a journal from before sessions (no session record): session 1, at its first sample's time
mkdir "$T/old"
python3 - "$T/old.lcmlog" "$T/old/mdqd-journal.lcmlog" "$T/first" <<'PY'
import struct, sys, time
data = open(sys.argv[1], "rb").read()
pos, out, first = 0, b"", None
while pos + 28 <= len(data):
    sync, num, ts, cl, dl = struct.unpack(">IqqII", data[pos:pos + 28])
    end = pos + 28 + cl + dl
    if data[pos + 28:pos + 28 + cl] == b"MDQ_SAMPLE":
        out += data[pos:end]
        first = ts if first is None else first
    pos = end
open(sys.argv[2], "wb").write(out)
open(sys.argv[3], "w").write(time.strftime("%Y-%m-%d %H:%M", time.gmtime(first / 1e6)))
PY
chmod 600 "$T/old/mdqd-journal.lcmlog"
run "$T/old" "$T/e4"
head -n 1 "$T/e4" | grep -q "^mdqd: resuming $N samples recorded $(cat "$T/first") (session 1)" ||
    { cat "$T/e4"; fail "old journal, first line: $(head -n 1 "$T/e4")"; }
[ "$(from_journal "$T/e4")" = "$N" ] || fail "old journal: replayed $(from_journal "$T/e4"), want $N"
run "$T/old" "$T/e4b" --new-session
head -n 1 "$T/e4b" | grep -q "^mdqd: new session 2 " || fail "old journal --new-session: $(head -n 1 "$T/e4b")"
echo "4. journal without a session record: $(head -n 1 "$T/e4")"

# 5. mdq-emit prints the session mdqd published (a new session: its samples are published)
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog" --config "$EX/mdqd.yaml" --journal "$T/cell/journal" \
    --new-session --publish-url "file://$T/out.lcmlog?mode=w" --quiet
"$BIN/mdq-emit" "$T/out.lcmlog" > "$T/emit.txt"
head -n 1 "$T/emit.txt" | grep -q "^session 4 (started $TODAY [0-2][0-9]:[0-5][0-9], 0 samples resumed from the journal; session 3 archived with $N samples)" ||
    { cat "$T/emit.txt"; fail "mdq-emit shows no session"; }
"$BIN/mdq-emit" --json "$T/out.lcmlog" | python3 -c '
import json, sys
s = json.load(sys.stdin)["session"]
assert s["session"] == 4 and s["journal_samples"] == 0 and s["archived_session"] == 3 \
    and s["archived_samples"] == int(sys.argv[1]), s' "$N" || fail "mdq-emit --json session"
"$BIN/mdq-emit" --yaml "$T/out.lcmlog" | grep -q "^  session: 4$" || fail "mdq-emit --yaml session"
# a log without a session (no journal): no session line, "session": null
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog" --config "$EX/mdqd.yaml" \
    --publish-url "file://$T/nojournal.lcmlog?mode=w" --quiet
"$BIN/mdq-emit" "$T/nojournal.lcmlog" | grep -q "^session" && fail "a session without a journal"
"$BIN/mdq-emit" --json "$T/nojournal.lcmlog" | python3 -c '
import json, sys; assert json.load(sys.stdin)["session"] is None' || fail "session not null"
echo "5. mdq-emit: $(head -n 1 "$T/emit.txt")"
# 6. bad input: a one-line reason and a non-zero exit
if "$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog" --config "$EX/mdqd.yaml" --new-session 2> "$T/e6"; then
    fail "--new-session without a journal accepted"; fi
grep -q "new-session needs a journal" "$T/e6" || fail "no reason: $(cat "$T/e6")"
: > "$T/file"
if "$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog" --config "$EX/mdqd.yaml" --journal "$T/file/j" 2> "$T/e7"; then
    fail "a journal under a file accepted"; fi
[ "$(wc -l < "$T/e7")" = 1 ] && grep -q "is not a directory" "$T/e7" || fail "reason: $(cat "$T/e7")"
echo "6. $(cat "$T/e6"); $(cat "$T/e7")"
echo "test_mdqd_session: ok"
