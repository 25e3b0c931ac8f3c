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
BIN="$BIN"
. "$HERE/udpm_ns.sh" # no fixed waits: wait_for, bound, received, idle
URL="udpm://239.255.76.67:7667?ttl=0"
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
