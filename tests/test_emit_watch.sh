#!/bin/sh
# mdq-emit --watch and --channel MDQ_STATUS.
#  1. --channel MDQ_STATUS prints mdqd's counters: every reason with its count, the same
#     numbers as mdqd's own summary line (text and JSON), not "2 bad".
#  2. --watch with a non-tty stdin: ends at EOF / on SIGTERM with rc 0, the last view shows
#     both cameras.
#  3. --watch live under tmux (send-keys / capture-pane): mdqd and the view are separate
#     processes on real udpm:// inside a network namespace this test makes (nothing leaves
#     its loopback), fed by lcm-logplayer. The screen refreshes in place while samples
#     arrive, shows each camera's status, samples and the rejections from MDQ_STATUS; q and
#     Ctrl-C exit with rc 0 and the terminal settings (stty -g) and the normal screen are
#     restored.
#     The observability and suggested-axis columns come from mdqd's guidance_t.
#  4. Ctrl-Z gives the shell its terminal back, fg resumes the view, q then exits with rc 0.
#  Without unshare / tmux the test FAILS, it does not skip.
#  No fixed waits: every step polls for what it needs (the view drawn, the final counts on
#  screen, a signal handler installed, a socket bound) for up to 60 s, then fails showing what
#  it saw, so a loaded machine makes the test slower, not red.
#   usage: test_emit_watch.sh BIN_DIR EXAMPLES_DIR
set -eu
BIN=$(cd "$1" && pwd); EX=$(cd "$2" && pwd); T=$(mktemp -d)
[ -z "${KEEP:-}" ] || echo "keeping $T"
trap 'tmux -S "$T/tmux.sock" kill-server 2>/dev/null || true
      tmux -S "$T/tmuxz.sock" kill-server 2>/dev/null || true; [ -n "${KEEP:-}" ] || rm -rf "$T"' EXIT
for c in tmux unshare lcm-logplayer python3 ss; do
    command -v $c >/dev/null || { echo "FAIL: $c not available"; exit 1; }
done
until_ok() { # until_ok SECONDS COMMAND...: run COMMAND every 0.1 s until it succeeds; 1 on timeout
    end=$(($(date +%s) + $1)); shift
    while ! "$@"; do [ "$(date +%s)" -lt "$end" ] || return 1; sleep 0.1; done
}
catches_term() { # catches_term PID: PID runs mdq-emit and has its SIGTERM handler installed
    [ "$(cat "/proc/$1/comm" 2>/dev/null)" = mdq-emit ] || return 1
    m=$(sed -n 's/^SigCgt:[[:space:]]*//p' "/proc/$1/status" 2>/dev/null) || return 1
    [ -n "$m" ] && [ $((0x${m#????????????} >> 14 & 1)) = 1 ]   # bit 14: SIGTERM (15)
}
"$BIN/mdq-sim" --out "$T/sim.lcmlog" --truth "$T/truth.json" --board "$EX/sim_board.yaml" \
    --intrinsics "$EX/sim_camera.yaml" --seed 5 --stations 9 --running 2>/dev/null

# ---- 1. --channel MDQ_STATUS against mdqd's own summary ----
# weighted (the default): mdq-sim's per-station robot error (0.02 mm, 0.002 deg) is taken
# by the fit's common variances (docs/lib/refine.md "Robot noise"), so the status is ok.
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$EX/mdqd.yaml" \
    --publish-url "file://$T/out.lcmlog?mode=w" 2> "$T/mdqd.err"
"$BIN/mdq-emit" --channel MDQ_STATUS "$T/out.lcmlog" > "$T/status.txt" 2> "$T/status.err"
"$BIN/mdq-emit" --channel MDQ_STATUS --json "$T/out.lcmlog" > "$T/status.json"
cat "$T/status.txt"
if grep -q "bad" "$T/status.err"; then echo "FAIL: status messages counted as bad"; exit 1; fi
python3 - "$T/mdqd.err" "$T/status.txt" "$T/status.json" <<'PY'
import json, re, sys
err = open(sys.argv[1]).read()
m = re.search(r"(\d+) samples accepted .*?, (\d+) rejected, (\d+) decode errors \(([^)]*)\)", err)
assert m, err
want = dict((k, int(v)) for k, v in (p.rsplit(" ", 1) for p in m.group(4).split(", ")))
assert want, err
text = open(sys.argv[2]).read()
got = dict((k, int(v)) for k, v in re.findall(r"^    (\w+) +(\d+)$", text, re.M))
assert got == want, (got, want)
assert "%s samples accepted" % m.group(1) in text and "%s rejected" % m.group(2) in text, text
j = json.load(open(sys.argv[3]))
nz = dict((k, v) for k, v in j["reasons"].items() if v)
assert nz == want and j["accepted"] == int(m.group(1)) and j["rejected"] == int(m.group(2)), j
assert j["per_camera"] is False and j["rejected"] == sum(j["reasons"].values()) - j["reasons"]["decode"]
print("status counters match mdqd's summary:", want)
PY

# ---- 2. --watch with a non-tty stdin ----
# stdin stays open until the view has printed the end of the log, then EOF ends it
mkfifo "$T/plain.in"
"$BIN/mdq-emit" --watch "$T/out.lcmlog" < "$T/plain.in" > "$T/plain.txt" &
W=$!
exec 3> "$T/plain.in"
until_ok 60 grep -q "log ended" "$T/plain.txt" ||
    { echo "FAIL: no 'log ended' in the non-tty view after 60 s:"; tail -n 20 "$T/plain.txt"; exit 1; }
exec 3>&-
wait $W  # rc 0 at EOF (set -e)
tail -n 20 "$T/plain.txt"
grep -q "^ca_1 .* ok  *9 " "$T/plain.txt" && grep -q "^ca_2 .* ok  *9 " "$T/plain.txt"
grep -q "log ended" "$T/plain.txt"
grep -q "^ca_1 .* ok  *9  sigma [0-9.]* deg [0-9.]* mm  *-*[01]\.00 -*[01]\.00 -*[01]\.00$" "$T/plain.txt"
if grep -q "$(printf '\033')" "$T/plain.txt"; then echo "FAIL: escapes in non-tty output"; exit 1; fi
timeout 60 "$BIN/mdq-emit" --watch --lcm-url memq:// < /dev/null > /dev/null  # EOF: rc 0
mkfifo "$T/in"    # a stdin that stays open: only the signal ends the view
"$BIN/mdq-emit" --watch --lcm-url memq:// < "$T/in" > "$T/term.txt" &
W=$!
exec 3> "$T/in"
until_ok 60 catches_term $W || { echo "FAIL: mdq-emit installed no SIGTERM handler in 60 s"; exit 1; }
kill -TERM $W
wait $W  # rc 0 (set -e)
exec 3>&-
grep -q "no calibration received yet" "$T/term.txt"
for bad in "--json" "--csv $T/r.csv"; do  # not a terminal view: one line, exit 2
    if "$BIN/mdq-emit" --watch $bad "$T/out.lcmlog" 2> "$T/err" < /dev/null; then exit 1; fi
    [ "$(wc -l < "$T/err")" -eq 1 ] && [ ! -e "$T/r.csv" ]
done

# ---- 3. live, under tmux, inside a network namespace ----
cat > "$T/run.sh" <<RUN
trap : INT  # this script survives the Ctrl-C it sends to mdq-emit, to record its rc
stty -g > "$T/stty.\$1.before"
"$BIN/mdq-emit" --watch --lcm-url "udpm://239.255.76.67:7667?ttl=0"
echo \$? > "$T/rc.\$1"
stty -g > "$T/stty.\$1.after"
RUN
cat > "$T/inner.sh" <<INNER
set -eu
ip link set lo up
ip route add 224.0.0.0/4 dev lo
URL="udpm://239.255.76.67:7667?ttl=0"
TM="tmux -S $T/tmux.sock"
"$BIN/mdqd" --lcm-url "\$URL" --config "$EX/mdqd.yaml" --quiet > /dev/null 2>&1 &
D=\$!
trap 'kill \$D 2>/dev/null || true; \$TM kill-server 2>/dev/null || true' EXIT
\$TM -f /dev/null new-session -d -x 120 -y 40 -s watch sh
wait_for() { # wait_for SECONDS WHAT COMMAND...: poll COMMAND until it succeeds, else say WHAT
    secs=\$1; end=\$((\$(date +%s) + secs)); what=\$2; shift 2
    while ! "\$@"; do
        if [ "\$(date +%s)" -ge "\$end" ]; then
            echo "FAIL: \$what (waited \$secs s); the screen:"; \$TM capture-pane -p -t watch; return 1
        fi
        sleep 0.1
    done
}
alt() { [ "\$(\$TM display -p -t watch '#{alternate_on}')" = "\$1" ]; }
# the view is up: alternate screen on AND its header drawn (the first frame comes after the
# switch, once LCM has been polled)
drawn() { alt 1 && \$TM capture-pane -p -t watch | grep -q "^mdq-emit --watch "; }
# both cameras done and mdqd's MDQ_STATUS (totals, last rejections) and guidance shown
final_view() {
    \$TM capture-pane -p -t watch > "$T/cap.final" &&
    grep -q "^ca_1 .* ok  *9  sigma " "$T/cap.final" && grep -q "^ca_2 .* ok  *9  sigma " "$T/cap.final" &&
    grep -q "rejected by reason (totals): .*moving [0-9]" "$T/cap.final" &&
    grep -q "last rejections ([0-9:]*): " "$T/cap.final" &&
    [ "\$(grep -c "  next: around-current, rotate " "$T/cap.final")" = 2 ]
}
# mdqd subscribed (its udpm socket bound) before anything is played
wait_for 60 "mdqd never bound its udpm socket" sh -c "ss -Huanp 'sport = :7667' | grep -q 'pid=\$D,'"
\$TM send-keys -t watch "sh $T/run.sh q" Enter
wait_for 60 "the view did not draw" drawn
lcm-logplayer -s 2 -l "\$URL" "$T/sim.lcmlog" &
P=\$!
i=0
while kill -0 \$P 2>/dev/null; do   # a screen every 0.5 s while the log plays
    i=\$((i + 1)); \$TM capture-pane -p -t watch > "$T/cap.\$i"; sleep 0.5
done
wait \$P
wait_for 60 "the view never showed both cameras ok with 9 samples, mdqd's totals and guidance" final_view
\$TM send-keys -t watch q
wait_for 60 "no rc after q" test -s "$T/rc.q"
wait_for 60 "the alternate screen stayed on after q" alt 0
# Ctrl-C: the same restore
\$TM send-keys -t watch "sh $T/run.sh c" Enter
wait_for 60 "the view did not draw (Ctrl-C run)" drawn
\$TM send-keys -t watch C-c
wait_for 60 "no rc after Ctrl-C" test -s "$T/rc.c"
wait_for 60 "the alternate screen stayed on after Ctrl-C" alt 0
\$TM capture-pane -p -t watch > "$T/cap.after"
kill -TERM \$D
wait \$D || true
INNER
unshare --net sh ${TRACE:+-x} "$T/inner.sh" || { echo "FAIL: the tmux run in a network namespace failed"; exit 1; }
# ---- 4. Ctrl-Z and fg (bash job control), on the log: the shell gets its terminal back ----
TZ="tmux -S $T/tmuxz.sock"
$TZ -f /dev/null new-session -d -x 120 -y 40 -s z bash --norc --noprofile
zalt() { [ "$($TZ display -p -t z '#{alternate_on}')" = "$1" ]; }
zwait() { until_ok 60 "$@"; }
$TZ send-keys -t z "stty -g > $T/z.before; $BIN/mdq-emit --watch $T/out.lcmlog" Enter
zwait zalt 1 || { echo "FAIL: the view did not start"; exit 1; }
$TZ send-keys -t z C-z
zwait zalt 0 || { echo "FAIL: Ctrl-Z left the alternate screen on"; exit 1; }
$TZ send-keys -t z "stty -g > $T/z.stopped; fg" Enter
zwait zalt 1 || { echo "FAIL: fg did not bring the view back"; exit 1; }
$TZ send-keys -t z q
zwait zalt 0 || { echo "FAIL: q after fg"; exit 1; }
$TZ send-keys -t z "echo \$? > $T/z.rc; stty -g > $T/z.after" Enter
zwait test -s "$T/z.after"
$TZ kill-server
[ "$(cat "$T/z.rc")" = 0 ] || { echo "FAIL: rc $(cat "$T/z.rc") after Ctrl-Z, fg, q"; exit 1; }
cmp -s "$T/z.before" "$T/z.stopped" && cmp -s "$T/z.before" "$T/z.after" ||
    { echo "FAIL: terminal settings not restored around Ctrl-Z"; exit 1; }
echo "Ctrl-Z, fg, q: rc 0, terminal restored while stopped and after"

echo "--- the view after the replay (tmux capture-pane) ---"
cat "$T/cap.final"
python3 - "$T" <<'PY'
import glob, os, re, sys
T = sys.argv[1]
row = re.compile(r"^(ca_[12]) +(\d) +eye-to-hand +(\S+) +(\d+) ", re.M)
caps = sorted(glob.glob(T + "/cap.[0-9]*"), key=lambda p: int(p.rsplit(".", 1)[1]))
seen = []
for p in caps:
    s = open(p).read()
    # refreshed in place: one header per screen, never a scrolled copy
    assert s.count("mdq-emit --watch") == 1 and s.count("CAMERA ") <= 1, (p, s)
    n = dict((m.group(1), int(m.group(4))) for m in row.finditer(s))
    if n: seen.append(n.get("ca_1", 0) + n.get("ca_2", 0))
assert len(seen) >= 3 and seen == sorted(seen) and seen[0] < seen[-1], seen
assert any(0 < x < 18 for x in seen), seen          # a screen caught mid-stream
f = open(T + "/cap.final").read()
rows = dict((m.group(1), (m.group(3), int(m.group(4)))) for m in row.finditer(f))
assert rows == {"ca_1": ("ok", 9), "ca_2": ("ok", 9)}, rows
assert "sigma rot deg" in f, f
# observability and the suggested axis from mdqd's guidance_t (MDQ_GUIDANCE), not the status
axis = re.compile(r"^(ca_[12]) +\d +eye-to-hand +ok +9  sigma \d\.\d{4} deg \d\.\d{3} mm +"
                  r"(-?\d\.\d\d) (-?\d\.\d\d) (-?\d\.\d\d)$", re.M)
ax = dict((m.group(1), [float(m.group(i)) for i in (2, 3, 4)]) for m in axis.finditer(f))
assert set(ax) == {"ca_1", "ca_2"}, f
assert all(abs(sum(v * v for v in a) - 1) < 1e-3 for a in ax.values()), ax
assert "(status)" not in f and f.count("  next: around-current, rotate ") == 2, f
assert re.search(r"rejected by reason \(totals\): .*moving \d+", f), f
assert re.search(r"last rejections \(\d\d:\d\d:\d\d\): ", f), f
for k in "qc":
    assert open("%s/rc.%s" % (T, k)).read().strip() == "0", k
    b, a = (open("%s/stty.%s.%s" % (T, k, w)).read() for w in ("before", "after"))
    assert a == b, (k, b, a)
after = open(T + "/cap.after").read()
assert "CAMERA" in after      # the last view printed on the normal screen at exit
print("tmux: %d screens, samples %s, q and Ctrl-C rc 0, terminal restored" % (len(caps), seen))
PY
echo "test_emit_watch: ok"
