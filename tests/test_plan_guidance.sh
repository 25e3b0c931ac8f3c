#!/bin/sh
# mdqd's guidance_t on a replayed simulated log, read back with mdq-emit: one line per
# calibration with the predicted sigma now (close to mdqd's own refined error bars), the next
# station around the current pose and a smaller sigma after it.
#   usage: test_plan_guidance.sh BIN_DIR EXAMPLES_DIR
set -eu
BIN=$1; EX=$2; T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
"$BIN/mdq-sim" --out "$T/sim.lcmlog" --truth "$T/truth.json" --board "$EX/sim_board.yaml" \
    --intrinsics "$EX/sim_camera.yaml" --seed 5 --stations 9 2> /dev/null
# weighted (the default): mdq-sim's per-station robot error is taken by the fit's common
# variances (docs/lib/refine.md "Robot noise"), so the status is ok. Guidance's information model is
# unweighted (it predicts the sigma of an unweighted fit).
"$BIN/mdqd" --lcm-url "file://$T/sim.lcmlog?speed=0" --config "$EX/mdqd.yaml" \
    --publish-url "file://$T/out.lcmlog?mode=w" --result "$T/result.json" --quiet
"$BIN/mdq-emit" "$T/out.lcmlog" > "$T/emit.txt"
grep -A1 "^guidance" "$T/emit.txt"
python3 - "$T/emit.txt" "$T/result.json" <<'PY'
import json, re, sys
txt = open(sys.argv[1]).read(); res = json.load(open(sys.argv[2]))
seen = 0
for m in re.finditer(r"^guidance (\S+) \(group (\d)\): (\d+) samples, predicted sigma of X now "
                     r"([0-9.]+) deg, ([0-9.]+) mm \(estimated noise\)\n  next \(around-current\): "
                     r".*sigma after ([0-9.]+) deg, ([0-9.]+) mm$", txt, re.M):
    cam, grp, n = m.group(1), int(m.group(2)), int(m.group(3))
    now_deg, now_mm, after_deg, after_mm = (float(m.group(i)) for i in range(4, 8))
    r = next(r for r in res if r["camera"] == cam and r["group"] == grp)
    assert n == r["samples"], (n, r["samples"])
    assert after_deg <= now_deg and after_mm <= now_mm and (after_deg < now_deg or after_mm < now_mm)
    # the known-noise prediction at the estimated noise vs the refinement's own error bars
    # (which carry a Student-t factor): within a factor 2
    sd, sm = r["sigma_rotation_rad"] * 57.29577951308232, r["sigma_translation_mm"]
    assert 0.5 < now_deg / sd < 2 and 0.5 < now_mm / sm < 2, (now_deg, sd, now_mm, sm)
    seen += 1
assert seen == 2, seen
print("test_plan_guidance: ok (%d calibrations)" % seen)
PY
