#!/bin/sh
# The security model (docs/security.md) at the command line and in the shipped unit:
# refused non-local URLs, the explicit ttl=0 default, no exec / no paths from messages in the
# daemon's code, the systemd unit's unprivileged user and sandbox. Network tests run in a
# network namespace this test creates (nothing leaves it).
#   usage: test_security.sh BIN_DIR SOURCE_DIR
set -eu
BIN=$(cd "$1" && pwd); SRC=$(cd "$2" && pwd); T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL $*"; exit 1; }
one_line() { [ "$(wc -l < "$1")" = 1 ] || { cat "$1"; fail "$2: not one line"; }; }

# 1. a udpm URL with ttl > 0 (command line or config) is refused with one line, exit 2
for url in "udpm://239.255.76.67:7667?ttl=1" "udpm://239.255.76.67:7667?ttl=32" \
           "tcpq://192.0.2.1:7700"; do
    if "$BIN/mdqd" --camera ca_1:1:eye-to-hand --lcm-url "$url" 2> "$T/err"; then
        fail "mdqd accepted $url"; fi
    one_line "$T/err" "$url"; grep -q -- "--allow-ttl" "$T/err" || fail "$url: no hint"
    if "$BIN/mdqd" --camera ca_1:1:eye-to-hand --lcm-url memq:// --publish-url "$url" 2> "$T/err"; then
        fail "mdqd accepted --publish-url $url"; fi
    echo "ok   refused: $url"
done
printf '%%YAML:1.0\n---\nlcm_url: "udpm://239.255.76.67:7667?ttl=2"\n' > "$T/cfg.yaml"
if "$BIN/mdqd" --config "$T/cfg.yaml" --camera ca_1:1:eye-to-hand 2> "$T/err"; then fail "config ttl=2 accepted"; fi
one_line "$T/err" "config ttl"; echo "ok   refused: lcm_url with ttl=2 in the config file"
"$BIN/mdqd" --help | grep -q "ttl=0" || fail "--help does not name the ttl=0 default"

# 2. in a private network namespace: the default URL (no --lcm-url) is udpm ttl=0 and works,
#    even with LCM_DEFAULT_URL pointing elsewhere; --allow-ttl runs, warning loudly
command -v unshare >/dev/null || fail "unshare not available"
command -v lcm-logplayer >/dev/null || fail "lcm-logplayer not available"
command -v ss >/dev/null || fail "ss not available (iproute2)"
"$BIN/mdq-sim" --out "$T/sim.lcmlog" --truth "$T/truth.json" --board "$SRC/examples/sim_board.yaml" \
    --intrinsics "$SRC/examples/sim_camera.yaml" --seed 9 --stations 4 2>/dev/null
cat > "$T/inner.sh" <<INNER
set -eu
BIN="$BIN"
. "$SRC/tests/udpm_ns.sh" # no fixed waits: wait_for, bound, received, idle
LCM_DEFAULT_URL="udpm://239.255.76.68:7668?ttl=7" "$BIN/mdqd" --config "$SRC/examples/mdqd.yaml" \
    --result "$T/default.json" --quiet 2> "$T/default.err" &
D=\$!
"$BIN/mdqd" --camera ca_9:1:eye-to-hand --lcm-url "udpm://239.255.76.69:7669?ttl=1" --allow-ttl \
    --quiet 2> "$T/allow.err" &
A=\$!
wait_for 60 "mdqd (default URL) did not subscribe" bound \$D 7667
wait_for 60 "mdqd --allow-ttl did not subscribe" bound \$A 7669
lcm-logplayer -s 8 -l "udpm://239.255.76.67:7667?ttl=0" "$T/sim.lcmlog"
wait_for 60 "mdqd still taking messages" idle
kill -TERM \$D \$A
wait \$D
wait \$A
INNER
unshare --net sh "$T/inner.sh" || fail "could not run in a new network namespace"
python3 -c "
import json; r = json.load(open('$T/default.json'))
assert all(c['samples'] > 0 for c in r), r
print('ok   default URL udpm ttl=0 (LCM_DEFAULT_URL ignored):', [(c['camera'], c['samples']) for c in r])"
grep -q "WARNING: .*ttl=1" "$T/allow.err" || { cat "$T/allow.err"; fail "--allow-ttl did not warn"; }
echo "ok   --allow-ttl: runs and warns: $(head -1 "$T/allow.err")"

# 3. the daemon never executes anything, and opens files only from its configuration
D="$SRC/drivers/mdqd"
if grep -nE '\b(system|popen|execl|execlp|execle|execv|execvp|execvpe|fork|dlopen)[[:space:]]*\(' \
        "$D"/*.c "$D"/*.cpp "$SRC"/drivers/plan/*.c; then fail "exec-like call in drivers/mdqd or drivers/plan"; fi
opens=$(grep -lE '\b(fopen|open|opendir|lcm_eventlog_create|FileStorage)[[:space:]]*\(' "$D"/*.c "$D"/*.cpp |
        xargs -n1 basename | sort | tr '\n' ' ')
[ "$opens" = "bench_ingest.c config.cpp daemon.c journal.c main.c " ] ||
    fail "files opened outside config/journal/main/replay: $opens"
# a calibration's plan (a path from --plan / the config) is read by guidance.c's
# mdqd_plan_load through the stations CSV reader, which opens only the path it is given
grep -nE '\b(fopen|open|opendir|lcm_eventlog_create)[[:space:]]*\(' "$SRC/drivers/plan/stations.c" |
    grep -v "fopen(path, \"r\")" && fail "drivers/plan/stations.c opens something other than its path"
[ "$(grep -c 'mdq_stations_read_csv(' "$D"/*.c | awk -F: '{s += $2} END {print s}')" = 1 ] &&
    grep -q 'mdq_stations_read_csv(path, ' "$D/guidance.c" ||
    fail "the stations reader called with something other than mdqd_plan_load's path"
grep -q 'mdqd_cal_add(&d->cal, cam, cc->group, cc->setup, cc->plan, ' "$D/daemon.c" &&
    [ "$(grep -c 'mdqd_cal_add(' "$D"/*.c | awk -F: '{s += $2} END {print s}')" = 2 ] &&
    grep -q 'mdqd_plan_load(d, d->ncalib - 1, plan, ' "$D/calib.c" &&
    [ "$(grep -c 'mdqd_plan_load(' "$D"/*.c | awk -F: '{s += $2} END {print s}')" = 2 ] ||
    fail "mdqd_plan_load called with something other than the configured plan"
# daemon.c opens only the --lcm-url log (mdqd_replay_log), never a name from a message
grep -nE '\b(fopen|open|lcm_eventlog_create)[[:space:]]*\(' "$D/daemon.c" | grep -v "fopen(path, \"rb\")" &&
    fail "daemon.c opens something other than the input log"
echo "ok   no exec, files opened only from the command line / config (config.cpp journal.c main.c daemon.c:replay guidance.c:plan via drivers/plan/stations.c)"

# 4. the shipped unit: an unprivileged user, sandboxed, ttl=0, no --allow-ttl
U="$D/mdqd.service"
for directive in "DynamicUser=yes" "NoNewPrivileges=yes" "CapabilityBoundingSet=$" \
                 "AmbientCapabilities=$" "ProtectSystem=strict" "ProtectHome=yes" "PrivateTmp=yes" \
                 "PrivateDevices=yes" "UMask=0077" "StateDirectoryMode=0700" "RestrictSUIDSGID=yes" \
                 "MemoryDenyWriteExecute=yes" "RestrictAddressFamilies=AF_INET AF_UNIX" \
                 "SystemCallFilter=@system-service" "ProtectKernelTunables=yes" "LockPersonality=yes"; do
    grep -qE "^$directive" "$U" || fail "mdqd.service lacks $directive"
done
grep -qE '^User=(root|0)$' "$U" && fail "mdqd.service runs as root"
grep -q 'ttl=0' "$U" || fail "mdqd.service ExecStart without ttl=0"
grep -q -- '--allow-ttl' "$U" && fail "mdqd.service passes --allow-ttl"
if command -v systemd-analyze >/dev/null 2>&1; then
    systemd-analyze verify "$U" 2>&1 | grep -v "mdqd: No such file\|/usr/local/bin/mdqd" || true
fi
echo "ok   mdqd.service: DynamicUser, no capabilities, read-only system, ttl=0"
echo "test_security_cli: ok"
