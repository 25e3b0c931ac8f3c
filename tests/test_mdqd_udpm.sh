#!/bin/sh
# End to end over real udpm:// between separate processes, inside a network namespace this
# test creates (nothing leaves the namespace's loopback). Needs unshare (root or user
# namespaces); without it the test FAILS, it does not skip.
#   usage: test_mdqd_udpm.sh BIN_DIR EXAMPLES_DIR
set -eu
BIN=$(cd "$1" && pwd); EX=$(cd "$2" && pwd); T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
HERE=$(cd "$(dirname "$0")" && pwd)
command -v unshare >/dev/null || { echo "FAIL: unshare not available"; exit 1; }
command -v lcm-logplayer >/dev/null || { echo "FAIL: lcm-logplayer not available"; exit 1; }
command -v ss >/dev/null || { echo "FAIL: ss not available"; exit 1; }
"$BIN/mdq-sim" --out "$T/sim.lcmlog" --truth "$T/truth.json" --board "$EX/sim_board.yaml" \
    --intrinsics "$EX/sim_camera.yaml" --seed 9 --stations 8 2>/dev/null
cat > "$T/inner.sh" <<INNER
set -eu
ip link set lo up
ip route add 224.0.0.0/4 dev lo
URL="udpm://239.255.76.67:7667?ttl=0"
# no fixed waits: poll for what is needed (sockets bound, mdqd idle) for up to 60 s
wait_for() { # wait_for SECONDS WHAT COMMAND...: poll COMMAND until it succeeds, else fail saying WHAT
    secs=\$1; end=\$((\$(date +%s) + secs)); what=\$2; shift 2
    while ! "\$@"; do
        [ "\$(date +%s)" -lt "\$end" ] || { echo "FAIL: \$what (waited \$secs s)"; ss -Huanp; return 1; }
        sleep 0.05
    done
}
bound() { ss -Huanp "sport = :\$2" | grep -q "pid=\$1,"; }  # bound PID PORT: subscribed (udpm)
received() { # the received count of mdqd's next MDQ_STATUS (one a second)
    "$BIN/mdq-emit" --channel MDQ_STATUS --lcm-url "udpm://239.255.76.67:7667?ttl=0" --count 1 \
        --json --timeout 10 | sed -n 's/^  "received": \([0-9]*\),\$/\1/p'
}
idle() { a=\$(received); b=\$(received); [ -n "\$a" ] && [ "\$a" = "\$b" ]; }  # took every message
# weighted (the default): mdq-sim's robot error is taken by the common variances
# (docs/lib/refine.md "Robot noise"); this test is about transport over udpm.
"$BIN/mdqd" --lcm-url "\$URL" --config "$EX/mdqd.yaml" --result "$T/result.json" --quiet &
D=\$!
# (stopped by SIGTERM once mdqd is done; the --timeout is only a bound)
"$BIN/mdq-emit" --lcm-url "\$URL" --json --timeout 120 > "$T/emit.json" &
E=\$!
wait_for 60 "mdqd did not subscribe" bound \$D 7667
wait_for 60 "mdq-emit did not subscribe" bound \$E 7667
lcm-logplayer -s 4 -l "\$URL" "$T/sim.lcmlog"
wait_for 60 "mdqd still taking messages" idle
kill -TERM \$D
wait \$D
kill -TERM \$E
wait \$E
INNER
unshare --net sh "$T/inner.sh" || { echo "FAIL: could not run in a new network namespace"; exit 1; }
python3 "$HERE/mdqd_check.py" "$T/result.json" "$T/truth.json" 0.5 0.1
python3 -c "
import json; d=json.load(open('$T/emit.json'))
print('mdq-emit over udpm:', [(c['camera'], c['samples']) for c in d['calibrations']])
assert len(d['calibrations']) == 2 and any(r['camera'] == 'ca_1->ca_2' for r in d['relations'])"
echo "test_mdqd_udpm: ok"
