# mdqd_check.py RESULT TRUTH MAX_MM MAX_DEG [--allow-weak]: every truth camera calibrated
# (status ok; with --allow-weak also weak, whose message is printed) within the bounds.
import json, math, sys
res = json.load(open(sys.argv[1])); truth = json.load(open(sys.argv[2]))
max_mm, max_deg = float(sys.argv[3]), float(sys.argv[4])
usable = ("ok", "weak") if "--allow-weak" in sys.argv[5:] else ("ok",)
def ang(q, r):
    d = q[0]*r[0] + q[1]*r[1] + q[2]*r[2] + q[3]*r[3]
    return math.degrees(2 * math.acos(min(1.0, abs(d))))
bad = 0
for t in truth["cameras"]:
    r = [r for r in res if r["camera"] == t["camera"] and r["group"] == t["group"]]
    if not r or r[0]["status"] not in usable:
        print("%s: not calibrated" % t["camera"]); bad = 1; continue
    r = r[0]; X = t["T_robot_cam"]
    if r["status"] != "ok": print("%s: %s: %s" % (t["camera"], r["status"], r["message"]))
    e_mm = math.dist(r["translation_mm"], X["translation_mm"])
    e_deg = ang(r["rotation_quaternion"], X["rotation_quaternion"])
    print("%s: %d samples, error %.3f mm %.4f deg, clock offset %d us (truth %d)"
          % (t["camera"], r["samples"], e_mm, e_deg, r["clock_offset_us"], truth["clock_offset_us"]))
    if e_mm > max_mm or e_deg > max_deg: bad = 1
sys.exit(bad)
