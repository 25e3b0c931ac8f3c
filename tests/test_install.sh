#!/bin/sh
# test_install.sh BUILD SRC WORK "PROGRAMS": install the build tree into a
# temporary prefix (what `make install PREFIX=...` runs), check what it put there, then build
# two out-of-tree consumers against it, one with pkg-config + cc and one with CMake's
# find_package (examples/link/), run them, and check they compute the same X as the installed
# mdq-calibrate --units m --input examples/jhu_pairs.csv. Also a DESTDIR install to /opt/mdq.
set -eu
B=$1 S=$2 W=$3 PROGS=$4
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$W"
mkdir -p "$W"
P="$W/prefix"

cmake --install "$B" --prefix "$P" >"$W/install.log" 2>&1 || { cat "$W/install.log"; fail "cmake --install"; }
echo "ok   cmake --install $B --prefix $P ($(wc -l <"$B/install_manifest.txt") files)"

# 1. programs: exactly the mdq programs, each with a sensible --help (exit 0) and a man page
for p in mdqd mdq-calibrate mdq-emit mdq-sim mdq-fs100 mdq-detect mdq-board; do
    case " $PROGS " in *" $p "*) ;; *) fail "program $p is not among the installed ($PROGS)";; esac
done
got=$(ls "$P/bin" | sort | tr '\n' ' ')
want=$(printf '%s\n' $PROGS | sort | tr '\n' ' ')
[ "$got" = "$want" ] || fail "bin/ has '$got', expected '$want' (no bench_/test programs)"
for p in $PROGS; do
    [ -x "$P/bin/$p" ] || fail "$p not executable"
    "$P/bin/$p" --help >"$W/help.txt" 2>"$W/help.err" || fail "$p --help exits $?"
    [ -s "$W/help.err" ] && fail "$p --help writes to stderr: $(head -1 "$W/help.err")"
    grep -qi "^usage: *$p" "$W/help.txt" || fail "$p --help does not start with 'usage: $p'"
    [ "$(grep -c -- '--' "$W/help.txt")" -ge 2 ] || fail "$p --help lists no options"
    man="$P/share/man/man1/$p.1.gz"
    [ -f "$man" ] || fail "no man page $man"
    zcat "$man" >"$W/man.1"
    grep -q '^\.TH "*'"$(echo "$p" | tr a-z A-Z)" "$W/man.1" || fail "$man: no .TH $p"
    grep -q '^\.SH NAME' "$W/man.1" && grep -q '^\.SH SYNOPSIS' "$W/man.1" &&
        grep -q '^\.SH DESCRIPTION' "$W/man.1" || fail "$man: no NAME / SYNOPSIS / DESCRIPTION section"
    grep -A1 '^\.SH NAME' "$W/man.1" | grep -q 'manual page for' && fail "$man: NAME has no description"
    opt=$(grep -o -- '--[a-z][a-z-]*' "$W/help.txt" | tail -1)
    grep -qF -e "$opt" -e "$(echo "$opt" | sed 's/-/\\-/g')" "$W/man.1" ||
        fail "$man does not carry the --help text"
done
echo "ok   bin/: $got(--help exit 0 on stdout; a man page each with NAME, SYNOPSIS, the --help text)"

# 2. libraries: libmdq.a, libmdq.so.0 (SONAME) exporting every function of mdq.h and only
#    mdq_* symbols, libmdqlcm.a
L="$P/lib"
for f in libmdq.a libmdqlcm.a libmdq.so libmdq.so.0; do [ -e "$L/$f" ] || fail "no lib/$f"; done
[ -L "$L/libmdq.so" ] && [ -L "$L/libmdq.so.0" ] || fail "libmdq.so / .so.0 are not symlinks"
soname=$(readelf -d "$L/libmdq.so" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
[ "$soname" = "libmdq.so.0" ] || fail "SONAME '$soname', expected libmdq.so.0"
nm -D --defined-only "$L/libmdq.so.0" | awk '{print $NF}' | sort -u >"$W/exported.txt"
other=$(grep -v '^mdq_' "$W/exported.txt" | tr '\n' ' ' || true)
[ -z "$other" ] || fail "libmdq.so exports non-mdq_ symbols: $other"
# the public headers: mdq.h and the module headers it includes (lib/mdq_internal.h is internal)
HEADERS="mdq.h $(sed -n 's/^#include "\([a-z0-9_]*\.h\)"$/\1/p' "$S/lib/mdq.h" | tr '\n' ' ')"
(cd "$S/lib" && grep -hE '^[A-Za-z_][A-Za-z0-9_ ]*[ *]mdq_[a-z0-9_]+\(' $HEADERS) |
    sed -E 's/^[^(]*[ *](mdq_[a-z0-9_]+)\(.*/\1/' | sort -u >"$W/declared.txt"
[ "$(wc -l <"$W/declared.txt")" -ge 40 ] || fail "found only $(wc -l <"$W/declared.txt") functions in mdq.h"
missing=$(comm -23 "$W/declared.txt" "$W/exported.txt" | tr '\n' ' ')
[ -z "$missing" ] || fail "libmdq.so.0 lacks functions of mdq.h: $missing"
echo "ok   libmdq.so.0: SONAME $soname, exports all $(wc -l <"$W/declared.txt") functions of mdq.h" \
     "($(wc -l <"$W/exported.txt") mdq_* symbols, nothing else); libmdq.a, libmdqlcm.a"

# 3. headers and messages
for h in $HEADERS; do
    cmp -s "$S/lib/$h" "$P/include/mdq/$h" || fail "include/mdq/$h missing or differs from lib/$h"
done
[ ! -e "$P/include/mdq/mdq_internal.h" ] || fail "include/mdq/mdq_internal.h installed (internal to lib/)"
[ -f "$P/include/mdq/fs100_msg.h" ] || fail "no include/mdq/fs100_msg.h"
n=0
for lcm in "$S"/lcmtypes/*.lcm; do
    t=$(basename "$lcm" .lcm)
    cmp -s "$lcm" "$P/share/mdq/lcmtypes/$t.lcm" || fail "share/mdq/lcmtypes/$t.lcm missing or differs"
    [ -f "$P/include/mdq/lcmtypes/mdq_$t.h" ] || fail "no generated header mdq/lcmtypes/mdq_$t.h"
    n=$((n + 1))
done
echo "ok   include/mdq/{$(echo $HEADERS | tr ' ' ','),fs100_msg.h}, $n messages: share/mdq/lcmtypes/*.lcm + include/mdq/lcmtypes/*.h"

# 4. nothing installed points back into the build or source tree (relocatable .pc / CMake files)
# (the prefix itself lies under the build tree here: its own path is taken out first)
for f in $(find "$P/lib/pkgconfig" "$P/lib/cmake" "$P/lib/systemd" "$P/etc" -type f); do
    if sed "s|$P||g" "$f" | grep -q -e "$B" -e "$S/"; then
        fail "$f names the build or source tree"
    fi
done
export PKG_CONFIG_PATH="$L/pkgconfig"
[ "$(cd "$(pkg-config --variable=prefix mdq)" && pwd -P)" = "$(cd "$P" && pwd -P)" ] ||
    fail "pkg-config prefix $(pkg-config --variable=prefix mdq) is not $P"
pkg-config --exists 'mdq >= 0.1' mdqlcm || fail "pkg-config mdq / mdqlcm"
echo "ok   mdq.pc / mdqlcm.pc $(pkg-config --modversion mdq), relocatable; no build/source paths"

# 5. the systemd unit and the default configuration, with the prefix's paths
U="$L/systemd/system/mdqd.service"
[ -f "$U" ] || fail "no lib/systemd/system/mdqd.service"
grep -qx "ExecStart=$P/bin/mdqd --config $P/etc/mdqd/mdqd.yaml --journal /var/lib/mdqd \\\\" "$U" ||
    fail "ExecStart does not use $P: $(grep ExecStart "$U")"
grep -qx "ReadOnlyPaths=$P/etc/mdqd" "$U" || fail "ReadOnlyPaths is not $P/etc/mdqd"
grep -q '/usr/local' "$U" && fail "the unit still names /usr/local"
cmp -s "$S/examples/mdqd.yaml" "$P/etc/mdqd/mdqd.yaml" || fail "etc/mdqd/mdqd.yaml is not examples/mdqd.yaml"
for f in sim_camera.yaml sim_board.yaml; do
    [ -f "$P/etc/mdqd/$f" ] || fail "etc/mdqd/$f (named by mdqd.yaml) missing"
done
# the installed daemon runs on the installed configuration (the shipped demo log replayed)
"$P/bin/mdqd" --lcm-url "file://$S/examples/demo.lcmlog?speed=0" --config "$P/etc/mdqd/mdqd.yaml" \
    --result "$W/mdqd.json" --quiet >"$W/mdqd.out" 2>&1 || { cat "$W/mdqd.out"; fail "mdqd on etc/mdqd/mdqd.yaml"; }
grep -q '"ca_1"' "$W/mdqd.json" || fail "mdqd --result has no camera ca_1"
echo "ok   etc/mdqd/mdqd.yaml (+ sim_camera.yaml, sim_board.yaml): the installed mdqd replays the demo log with it"
if command -v systemd-analyze >/dev/null 2>&1; then
    systemd-analyze verify "$U" >"$W/verify.txt" 2>&1 || { cat "$W/verify.txt"; fail "systemd-analyze verify"; }
    grep -i 'mdqd' "$W/verify.txt" && fail "systemd-analyze verify complains about mdqd.service"
    echo "ok   mdqd.service: ExecStart=$P/bin/mdqd --config $P/etc/mdqd/mdqd.yaml; systemd-analyze verify passes"
else
    echo "ok   mdqd.service paths (systemd-analyze not installed: verify skipped)"
fi

# 6. the reference: the installed mdq-calibrate on the real jhu pairs (refined and closed form)
J="$S/examples/jhu_pairs.csv"
"$P/bin/mdq-calibrate" --units m --input "$J" >"$W/ref.json" || fail "mdq-calibrate refined"
"$P/bin/mdq-calibrate" --units m --input "$J" --method mdq >"$W/ref_mdq.json" || fail "mdq-calibrate mdq"

# 7. consumer 1: pkg-config + cc (shared libmdq.so.0; mdqlcm.pc for the message program)
E="$S/examples/link"
CC=${CC:-cc}
# shellcheck disable=SC2046
$CC -std=c99 -pedantic -Wall -Wextra -Werror $(pkg-config --cflags mdq) "$E/calibrate.c" \
    -o "$W/pc_calibrate" $(pkg-config --libs mdq) || fail "cc with pkg-config mdq"
# shellcheck disable=SC2046
$CC -std=c99 -Wall -Wextra -Werror $(pkg-config --cflags mdqlcm) "$E/calibration_msg.c" \
    -o "$W/pc_calibration_msg" $(pkg-config --libs mdqlcm) || fail "cc with pkg-config mdqlcm"
readelf -d "$W/pc_calibrate" | grep -q 'NEEDED.*\[libmdq.so.0\]' || fail "pc_calibrate does not link libmdq.so.0"
LD_LIBRARY_PATH="$L" "$W/pc_calibrate" --units m "$J" >"$W/pc.txt" || fail "pc_calibrate"
LD_LIBRARY_PATH="$L" "$W/pc_calibration_msg" <"$W/pc.txt" >"$W/pc_msg.txt" || fail "pc_calibration_msg"
echo "ok   consumer 1: cc \$(pkg-config --cflags --libs mdq) calibrate.c (NEEDED libmdq.so.0), mdqlcm"

# 8. consumer 2: CMake find_package(mdq) -> mdq::mdq, mdq::lcmtypes
cmake -S "$E" -B "$W/cmake-consumer" -DCMAKE_PREFIX_PATH="$P" -DCMAKE_BUILD_TYPE=Release \
      >"$W/consumer.log" 2>&1 || { cat "$W/consumer.log"; fail "consumer cmake configure"; }
cmake --build "$W/cmake-consumer" >>"$W/consumer.log" 2>&1 || { cat "$W/consumer.log"; fail "consumer build"; }
"$W/cmake-consumer/calibrate" --units m "$J" >"$W/cm.txt" || fail "cmake calibrate"
"$W/cmake-consumer/calibration_msg" <"$W/cm.txt" >"$W/cm_msg.txt" || fail "cmake calibration_msg"
"$W/cmake-consumer/calibrate_static" --units m "$J" >"$W/cm_static.txt" || fail "cmake calibrate_static"
readelf -d "$W/cmake-consumer/calibrate" | grep -q 'NEEDED.*\[libmdq.so.0\]' || fail "mdq::mdq is not libmdq.so.0"
readelf -d "$W/cmake-consumer/calibrate_static" | grep -q 'libmdq' && fail "mdq::mdq_static links libmdq.so"
echo "ok   consumer 2: find_package(mdq), mdq::mdq (libmdq.so.0), mdq::mdq_static (libmdq.a), mdq::lcmtypes (memq:// round trip)"

# 9. the same X everywhere (numerically: |a - b| <= 1e-9 max(1, |b|) per element, mm)
python3 - "$W" <<'EOF' || fail "consumers disagree with mdq-calibrate"
import json, sys
w = sys.argv[1]
def lines(name):
    out = {}
    for l in open(f"{w}/{name}"):
        f = l.split()
        key = f[0] if f[0] != "received" else "received"
        out[key] = [float(v) for v in f[-8:]]
    return out
ref = json.load(open(f"{w}/ref.json"))
ref_mdq = json.load(open(f"{w}/ref_mdq.json"))
assert ref["status"] in ("ok", "weak"), ref["status"]
want = {"refined": ref["dual_quaternion"], "mdq": ref_mdq["dual_quaternion"]}
worst = 0.0
for name in ("pc.txt", "cm.txt", "cm_static.txt", "pc_msg.txt", "cm_msg.txt"):
    got = lines(name)
    for key, x in got.items():
        w8 = want["refined" if key == "received" else key]
        for a, b in zip(x, w8):
            d = abs(a - b) / max(1.0, abs(b))
            worst = max(worst, d)
            if d > 1e-9:
                sys.exit(f"{name} {key}: {x} vs mdq-calibrate {w8}")
print(f"ok   X (refined, mdq, and through mdq_calibration_t) of both consumers = mdq-calibrate's "
      f"(worst relative difference {worst:.1e}); X = {[round(v, 6) for v in want['refined']]}")
EOF

# 10. DESTDIR + another prefix: files under DESTDIR, paths in the unit without DESTDIR
DESTDIR="$W/dest" cmake --install "$B" --prefix /opt/mdq >"$W/install2.log" 2>&1 ||
    { cat "$W/install2.log"; fail "DESTDIR install"; }
[ -x "$W/dest/opt/mdq/bin/mdq-calibrate" ] || fail "DESTDIR: no dest/opt/mdq/bin/mdq-calibrate"
grep -q "^ExecStart=/opt/mdq/bin/mdqd --config /opt/mdq/etc/mdqd/mdqd.yaml " \
    "$W/dest/opt/mdq/lib/systemd/system/mdqd.service" || fail "DESTDIR unit paths"
[ -f "$W/dest/opt/mdq/etc/mdqd/mdqd.yaml" ] || fail "DESTDIR: no etc/mdqd/mdqd.yaml"
echo "ok   DESTDIR=$W/dest --prefix /opt/mdq: files under DESTDIR, unit names /opt/mdq"
echo "test_install: ok"
