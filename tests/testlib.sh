# testlib.sh - sourced (". tests/testlib.sh") by the shell tests that count their failures
# instead of stopping at the first: T, a temporary directory removed on exit; failures, the
# count; pass NAME prints "ok   NAME"; fail NAME WHY prints "FAIL NAME: WHY" and counts it.
# The test ends with its own summary and exits non-zero when failures > 0.
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
failures=0
pass() { echo "ok   $1"; }
fail() { echo "FAIL $1: $2"; failures=$((failures + 1)); }
