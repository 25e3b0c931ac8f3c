# udpm_ns.sh - sourced inside the private network namespace (unshare --net) of the udpm tests
# (test_mdqd_udpm.sh, test_security.sh): brings the namespace's loopback up with the
# multicast route, and gives the polls that replace fixed waits. Needs BIN (the programs).
#   wait_for SECONDS WHAT COMMAND...  poll COMMAND until it succeeds, else fail saying WHAT
#   bound PID PORT                    PID has a UDP socket on PORT (subscribed, udpm)
#   received                          the received count of mdqd's next MDQ_STATUS (1 Hz)
#   idle                              two MDQ_STATUS in a row with one count: took every message
ip link set lo up
ip route add 224.0.0.0/4 dev lo
wait_for() {
    secs=$1; end=$(($(date +%s) + secs)); what=$2; shift 2
    while ! "$@"; do
        [ "$(date +%s)" -lt "$end" ] || { echo "FAIL: $what (waited $secs s)"; ss -Huanp; return 1; }
        sleep 0.05
    done
}
bound() { ss -Huanp "sport = :$2" | grep -q "pid=$1,"; }
received() {
    "$BIN/mdq-emit" --channel MDQ_STATUS --lcm-url "udpm://239.255.76.67:7667?ttl=0" --count 1 \
        --json --timeout 10 | sed -n 's/^  "received": \([0-9]*\),$/\1/p'
}
idle() { a=$(received); b=$(received); [ -n "$a" ] && [ "$a" = "$b" ]; }
