#!/usr/bin/env python3
"""test_format.py - mdq-calibrate --format and mdq-emit --format.

Every format is parsed back by a tiny parser here (python3's yaml and xml modules, shlex, a
regex) and must give X of the JSON result within 1e-9 (fs100: within its rounding). The
rotation maths here is written independently of libmdq (quaternion -> matrix, Rz Ry Rx).
Then the frames, the refusals (unknown format, bad frame names, unusable status, unwritable
output: one line, non-zero, nothing written) and mdq-emit's hook.

usage: test_format.py MDQ-CALIBRATE SRCDIR [MDQ-EMIT MDQD [MDQ-SIM]]
"""
import ast
import json
import math
import os
import re
import shlex
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import yaml

CAL, SRC = sys.argv[1], sys.argv[2]
EMIT = sys.argv[3] if len(sys.argv) > 3 else None
MDQD = sys.argv[4] if len(sys.argv) > 4 else None
SIM = sys.argv[5] if len(sys.argv) > 5 else None
JHU = os.path.join(SRC, "examples", "jhu_pairs.csv")
TMP = tempfile.mkdtemp(prefix="mdq_fmt_")
fails = 0


def ok(cond, what, detail=""):
    global fails
    print(("PASS " if cond else "FAIL ") + what + ("" if cond else ": " + str(detail)))
    if not cond:
        fails += 1


def run(*args, prog=None):
    p = subprocess.run([prog or CAL] + list(args), capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def q_to_R(w, x, y, z):
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def matmul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def rzyx(roll, pitch, yaw):  # fixed axes x, then y, then z: R = Rz(yaw) Ry(pitch) Rx(roll)
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                              math.sin(pitch), math.cos(yaw), math.sin(yaw))
    Rx = [[1, 0, 0], [0, cr, -sr], [0, sr, cr]]
    Ry = [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]
    Rz = [[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]
    return matmul(Rz, matmul(Ry, Rx))


def err(R, t_mm, ref):
    """max |difference| of rotation entries and translation (mm) against the JSON's X."""
    M = ref["matrix"]
    e = max(abs(R[i][j] - M[i][j]) for i in range(3) for j in range(3))
    return e, max(abs(t_mm[i] - M[i][3]) for i in range(3))


def no_comment(s):
    return "\n".join(l for l in s.splitlines() if not l.startswith("#"))


def parse_back(fmt, out):
    """(R, t_mm, frames dict) from a format's text."""
    if fmt == "yaml":
        d = yaml.safe_load(out)
        M = d["matrix_mm"]
        R = [row[:3] for row in M[:3]]
        q = d["rotation_quaternion_wxyz"]
        R2 = q_to_R(*q)
        assert max(abs(R[i][j] - R2[i][j]) for i in range(3) for j in range(3)) < 1e-12
        dq = d["dual_quaternion"]
        assert len(dq) == 8 and dq[:4] == q
        return R, d["translation_mm"], {"parent": d["parent_frame"], "child": d["child_frame"],
                                        "transform": d["transform"]}
    if fmt == "text":
        t = [float(v) for v in re.search(r"^translation mm: (.*)$", out, re.M).group(1).split()]
        q = [float(v) for v in re.search(r"^quaternion w x y z: (.*)$", out, re.M).group(1).split()]
        m = re.match(r"^(T_\w+) \(([\w-]+)\): pose of (\S+) in (\S+)$", out.splitlines()[0])
        return q_to_R(*q), t, {"transform": m.group(1), "child": m.group(3), "parent": m.group(4)}
    if fmt == "ros2":
        lines = [l for l in out.splitlines() if l.startswith("ros2 run")]
        assert len(lines) == 1
        a = shlex.split(lines[0])
        assert a[:4] == ["ros2", "run", "tf2_ros", "static_transform_publisher"], a[:4]
        kv = dict(zip(a[4::2], a[5::2]))
        assert sorted(kv) == sorted(["--x", "--y", "--z", "--qx", "--qy", "--qz", "--qw",
                                     "--frame-id", "--child-frame-id"]), kv
        # the launch snippets carry the same arguments
        xmlnode = [l[2:] for l in out.splitlines() if l.startswith("# <node")][0]
        node = ET.fromstring(xmlnode)
        assert node.get("pkg") == "tf2_ros" and node.get("exec") == "static_transform_publisher"
        assert shlex.split(node.get("args")) == a[4:], (node.get("args"), a[4:])
        pyl = [l[2:] for l in out.splitlines() if l.startswith("# Node(")][0]
        arglist = ast.literal_eval(re.search(r"arguments=(\[.*\])", pyl).group(1))
        assert arglist == a[4:], arglist
        f = lambda k: float(kv[k])
        R = q_to_R(f("--qw"), f("--qx"), f("--qy"), f("--qz"))
        return R, [f("--x") * 1000, f("--y") * 1000, f("--z") * 1000], \
            {"parent": kv["--frame-id"], "child": kv["--child-frame-id"],
             "transform": re.search(r"# (T_\w+):", out).group(1)}
    if fmt == "easy_handeye":
        d = yaml.safe_load(out)
        # easy_handeye's HandeyeCalibrationParameters(**d['parameters']) takes exactly these
        keys = {"namespace", "move_group_namespace", "move_group", "eye_on_hand",
                "robot_base_frame", "robot_effector_frame", "tracking_base_frame",
                "tracking_marker_frame", "freehand_robot_movement"}
        assert set(d) == {"parameters", "transformation"}, set(d)
        assert set(d["parameters"]) == keys, set(d["parameters"]) ^ keys
        tr = d["transformation"]
        assert set(tr) == {"x", "y", "z", "qx", "qy", "qz", "qw"}
        p = d["parameters"]
        parent = p["robot_effector_frame"] if p["eye_on_hand"] else p["robot_base_frame"]
        return q_to_R(tr["qw"], tr["qx"], tr["qy"], tr["qz"]), \
            [tr["x"] * 1000, tr["y"] * 1000, tr["z"] * 1000], \
            {"parent": parent, "child": p["tracking_base_frame"], "eye_on_hand": p["eye_on_hand"],
             "transform": re.search(r"# (T_\w+):", out).group(1)}
    if fmt == "easy_handeye2":
        d = yaml.safe_load(out)
        # easy_handeye2_msgs/HandeyeCalibration{Parameters} fields (set_message_fields)
        keys = {"name", "calibration_type", "robot_base_frame", "robot_effector_frame",
                "tracking_base_frame", "tracking_marker_frame", "freehand_robot_movement",
                "move_group_namespace", "move_group"}
        assert set(d) == {"parameters", "transform"}, set(d)
        assert set(d["parameters"]) == keys, set(d["parameters"]) ^ keys
        tt, rr = d["transform"]["translation"], d["transform"]["rotation"]
        assert all(isinstance(v, float) for v in list(tt.values()) + list(rr.values()))
        p = d["parameters"]
        eih = p["calibration_type"] == "eye_in_hand"
        assert p["calibration_type"] in ("eye_in_hand", "eye_on_base")
        return q_to_R(rr["w"], rr["x"], rr["y"], rr["z"]), \
            [tt["x"] * 1000, tt["y"] * 1000, tt["z"] * 1000], \
            {"parent": p["robot_effector_frame"] if eih else p["robot_base_frame"],
             "child": p["tracking_base_frame"], "eye_on_hand": eih,
             "transform": re.search(r"# (T_\w+):", out).group(1)}
    if fmt == "urdf":
        j = ET.fromstring(out)
        assert j.tag == "joint" and j.get("type") == "fixed"
        o = j.find("origin")
        xyz = [float(v) for v in o.get("xyz").split()]
        r, p, y = [float(v) for v in o.get("rpy").split()]
        return rzyx(r, p, y), [v * 1000 for v in xyz], \
            {"parent": j.find("parent").get("link"), "child": j.find("child").get("link"),
             "transform": re.search(r"<!-- (T_\w+):", out).group(1)}
    if fmt == "fs100":
        v = {}
        for l in no_comment(out).splitlines():
            m = re.match(r"^(X|Y|Z|Rx|Ry|Rz)\s+(-?\d+\.\d+) (mm|deg)$", l)
            assert m, l
            assert len(m.group(2).split(".")[1]) == (3 if m.group(3) == "mm" else 4), l
            v[m.group(1)] = float(m.group(2))
        d = math.pi / 180
        m = re.search(r"# (T_\w+): pose of (\S+) in (\S+) ", out)
        return rzyx(v["Rx"] * d, v["Ry"] * d, v["Rz"] * d), [v["X"], v["Y"], v["Z"]], \
            {"transform": m.group(1), "child": m.group(2), "parent": m.group(3)}
    if fmt in ("matrix", "matrix_m"):
        rows = [[float(x) for x in l.split()] for l in no_comment(out).splitlines()]
        assert len(rows) == 4 and all(len(r) == 4 for r in rows) and rows[3] == [0, 0, 0, 1]
        s = 1000.0 if fmt == "matrix_m" else 1.0
        unit = re.search(r"translation in (mm|m)\b", out).group(1)
        assert unit == ("m" if fmt == "matrix_m" else "mm"), unit
        m = re.search(r"# (T_\w+): pose of (\S+) in (\S+) ", out)
        return [r[:3] for r in rows[:3]], [rows[i][3] * s for i in range(3)], \
            {"transform": m.group(1), "child": m.group(2), "parent": m.group(3)}
    raise ValueError(fmt)


FORMATS = ["yaml", "text", "ros2", "easy_handeye", "easy_handeye2", "urdf", "fs100", "matrix",
           "matrix_m"]


def check_all(label, base, setup, parent, child, transform):
    rc, out, e = run(*base)
    ok(rc == 0, f"{label}: json exit 0", e)
    ref = json.loads(out)
    for fmt in FORMATS:
        extra = ["--format", "matrix", "--units-out", "m"] if fmt == "matrix_m" else \
            ["--format", fmt]
        rc, out, e = run(*(base + extra))
        if rc != 0:
            ok(False, f"{label}: --format {fmt} exit 0", e)
            continue
        try:
            R, t, fr = parse_back(fmt, out)
        except Exception as x:  # noqa: BLE001 - report and continue
            ok(False, f"{label}: --format {fmt} parses", repr(x) + "\n" + out)
            continue
        er, et = err(R, t, ref)
        if fmt == "fs100":
            # 0.5e-4 deg per angle, 0.5 um per axis
            ok(er < 3 * 0.5e-4 * math.pi / 180 and et <= 0.0005 + 1e-9,
               f"{label}: fs100 within its rounding (R {er:.2g}, t {et:.2g} mm)", (er, et))
        else:
            ok(er < 1e-9 and et < 1e-9,
               f"{label}: --format {fmt} parsed back = X (R {er:.1e}, t {et:.1e} mm)", (er, et))
        ok(fr["parent"] == parent and fr["child"] == child and fr["transform"] == transform,
           f"{label}: {fmt} names {transform}, {parent} -> {child}", fr)
        if "eye_on_hand" in fr:
            ok(fr["eye_on_hand"] == (setup == "eye-in-hand"), f"{label}: {fmt} eye_on_hand", fr)
    return ref


# eye-to-hand, the shipped jhu pairs, default frames
check_all("jhu", ["--units", "m", "--input", JHU], "eye-to-hand", "base_link", "camera_link",
          "T_robot_cam")
# custom frames
check_all("jhu frames", ["--units", "m", "--input", JHU, "--parent-frame", "world",
                         "--child-frame", "cell/cam_optical"], "eye-to-hand", "world",
          "cell/cam_optical", "T_robot_cam")
# eye-in-hand, synthetic
eih = os.path.join(TMP, "eih.csv")
with open(eih, "w") as f:
    subprocess.run([sys.executable, os.path.join(SRC, "tests", "trust_pairs.py"), "synth",
                    "--setup", "eye-in-hand", "--n", "20", "--noise", "0.002", "--seed", "5"],
                   stdout=f, check=True)
check_all("eye-in-hand", ["--setup", "eye-in-hand", "--input", eih], "eye-in-hand", "tool0",
          "camera_link", "T_ee_cam")

# --output FILE gets exactly what stdout gets
outp = os.path.join(TMP, "x.urdf")
rc, so, _ = run("--units", "m", "--input", JHU, "--format", "urdf")
rc2, so2, _ = run("--units", "m", "--input", JHU, "--format", "urdf", "--output", outp)
ok(rc == rc2 == 0 and so2 == "" and open(outp).read() == so, "--output FILE = stdout's text")
ok([n for n in os.listdir(TMP) if ".tmp." in n] == [], "no temporary left beside --output")


# a symlinked --output: the file it names gets the text, the link stays a link
real = os.path.join(TMP, "real.txt")
link = os.path.join(TMP, "link.txt")
with open(real, "w") as f:
    f.write("old\n")
os.symlink(real, link)
rc, so, e = run("--units", "m", "--input", JHU, "--format", "matrix", "--output", link)
ok(rc == 0 and os.path.islink(link) and open(real).read().count("T_robot_cam") == 1,
   "--output through a symlink writes its target", e)
os.unlink(link)
os.unlink(real)

# ---------------------------------------------------------------- bad input --
def refused(label, args, code, needle=None, out_path=None):
    rc, out, e = run(*args)
    lines = [l for l in e.splitlines() if l.strip()]
    good = rc == code and out == "" and len(lines) == 1 and (needle is None or needle in e)
    if out_path is not None:
        good = good and not os.path.exists(out_path)
    ok(good, f"refused: {label} (exit {rc}, one line)", (rc, out[:200], e))


base = ["--units", "m", "--input", JHU]
refused("unknown format", base + ["--format", "ros"], 2, "unknown --format 'ros'")
refused("empty format", base + ["--format", ""], 2, "unknown --format")
for bad in ["camera link", 'cam"era', "cam'era", "", "/camera", "1cam", "cam<x>", "a" * 200]:
    refused(f"--child-frame {bad[:20]!r}", base + ["--format", "ros2", "--child-frame", bad], 2,
            "--child-frame")
    refused(f"--parent-frame {bad[:20]!r}", base + ["--format", "urdf", "--parent-frame", bad], 2,
            "--parent-frame")
refused("--units-out with urdf", base + ["--format", "urdf", "--units-out", "m"], 2, "--units-out")
refused("--units-out km", base + ["--format", "matrix", "--units-out", "km"], 2, "--units-out")
nodir = os.path.join(TMP, "no", "such", "dir", "out.txt")
refused("unwritable --output", base + ["--format", "ros2", "--output", nodir], 1, "cannot write",
        out_path=nodir)
if os.path.exists("/dev/full"):
    refused("--output /dev/full (write error)", base + ["--format", "matrix", "--output",
                                                        "/dev/full"], 1, "cannot write")
    with open("/dev/full", "w") as full:
        p = subprocess.run([CAL] + base + ["--format", "ros2"], stdout=full,
                           stderr=subprocess.PIPE, text=True)
    ok(p.returncode == 1 and "cannot write" in p.stderr, "stdout full: exit 1, one line", p.stderr)
refused("--output is a directory", base + ["--format", "matrix", "--output", TMP], 1,
        "cannot write")
# an existing file is not clobbered by a failed run (the status refusal below writes nothing)
keep = os.path.join(TMP, "keep.txt")
with open(keep, "w") as f:
    f.write("previous\n")
# an unusable status: the data fit the other setup far better -> inconsistent, exit 3
for fmt in ["ros2", "urdf", "easy_handeye", "fs100", "matrix", "yaml", "text"]:
    rc, out, e = run("--setup", "eye-to-hand", "--input", eih, "--format", fmt, "--output", keep)
    lines = [l for l in e.splitlines() if l.strip()]
    ok(rc == 3 and out == "" and len(lines) == 1 and "inconsistent" in e and
       open(keep).read() == "previous\n",
       f"status inconsistent: --format {fmt} prints no transform, exit 3, one line", (rc, e))
rc, out, e = run("--setup", "eye-to-hand", "--input", eih)
ok(rc == 3 and json.loads(out)["status"] == "inconsistent", "status inconsistent: json still written")

# ---------------------------------------------------------------- mdq-emit --
if EMIT and MDQD:
    log = os.path.join(TMP, "cal.lcmlog")
    p = subprocess.run([MDQD, "--lcm-url",
                        "file://" + os.path.join(SRC, "examples", "demo.lcmlog") + "?speed=0",
                        "--config", os.path.join(SRC, "examples", "mdqd.yaml"), "--publish-url",
                        "file://" + log + "?mode=w", "--quiet"], capture_output=True, text=True)
    rc, js, e = run("--json", log, prog=EMIT)
    cams = [c for c in json.loads(js)["calibrations"] if c["dual_quaternion"]] if rc == 0 else []
    ok(len(cams) >= 1, "mdq-emit: the demo log gives a usable calibration", (rc, e, p.stderr[-300:]))
    rc2, js2, _ = run("--format", "json", log, prog=EMIT)
    ok(rc2 == rc and js2 == js, "mdq-emit --format json = --json")
    rc2, y2, _ = run("--format", "yaml", log, prog=EMIT)
    rc3, y3, _ = run("--yaml", log, prog=EMIT)
    ok(rc2 == rc3 and y2 == y3, "mdq-emit --format yaml = --yaml")
    rc2, t2, _ = run(log, prog=EMIT)
    rc3, t3, _ = run("--format", "text", log, prog=EMIT)
    ok(rc2 == rc3 and t2 == t3, "mdq-emit --format text = the default text")
    multi = len(cams) > 1
    for fmt in ["ros2", "urdf", "matrix", "easy_handeye", "fs100"]:
        rc, out, e = run("--format", fmt, log, prog=EMIT)
        sep = "---\n" if fmt == "easy_handeye" else "\n\n"
        blocks = [b for b in out.split(sep) if b.strip()]
        good = rc == 0 and len(blocks) == len(cams)
        worst = 0.0
        for c, b in zip(cams, blocks):
            t = c["translation_mm"]
            ref = {"matrix": [r + [t[i]] for i, r in enumerate(q_to_R(*c["rotation_quaternion"]))]}
            try:
                R, tt, fr = parse_back(fmt, b if fmt != "easy_handeye" else b)
            except Exception as x:  # noqa: BLE001
                ok(False, f"mdq-emit --format {fmt} parses", repr(x) + b)
                good = False
                continue
            er, et = err(R, tt, ref)
            worst = max(worst, er, et) if fmt != "fs100" else worst
            want_child = c["camera"] if multi else "camera_link"
            good = good and fr["transform"] == c["transform"] and fr["child"] == want_child
            if fmt == "fs100":
                good = good and er < 3 * 0.5e-4 * math.pi / 180 and et <= 0.0005 + 1e-9
            else:
                good = good and er < 1e-9 and et < 1e-9
        ok(good, f"mdq-emit --format {fmt}: {len(cams)} camera(s) parsed back = the JSON's X "
           f"(worst {worst:.1e})", (rc, e, out[:300]))
    rc, out, e = run("--format", "ros", log, prog=EMIT)
    ok(rc == 2 and out == "" and len(e.splitlines()) == 1, "mdq-emit: unknown --format refused", e)
    rc, out, e = run("--format", "ros2", "--child-frame", "my cam", log, prog=EMIT)
    ok(rc == 2 and out == "" and len(e.splitlines()) == 1, "mdq-emit: bad --child-frame refused", e)
    rc, out, e = run("--format", "ros2", "--parent-frame", "world", log, prog=EMIT)
    ok(rc == 0 and len([l for l in out.splitlines() if l.startswith("ros2 run") and
                        "--frame-id world --child-frame-id " in l]) == len(cams),
       "mdq-emit: --parent-frame used", out)
    rc, out, e = run("--format", "ros2", "--child-frame", "cam_left", log, prog=EMIT)
    if multi:
        ok(rc == 2 and out == "" and len(e.splitlines()) == 1,
           "mdq-emit: one --child-frame for several cameras refused", (rc, e))
    else:
        ok(rc == 0 and "--child-frame-id cam_left" in out, "mdq-emit: --child-frame used", out)

if EMIT and MDQD and SIM:   # a too-few calibration: no transform in any pasteable format
    sim, out2 = os.path.join(TMP, "sim2.lcmlog"), os.path.join(TMP, "out2.lcmlog")
    subprocess.run([SIM, "--out", sim, "--truth", os.path.join(TMP, "truth2.json"), "--board",
                    os.path.join(SRC, "examples", "sim_board.yaml"), "--intrinsics",
                    os.path.join(SRC, "examples", "sim_camera.yaml"), "--seed", "3",
                    "--stations", "2"], capture_output=True)
    subprocess.run([MDQD, "--lcm-url", "file://" + sim + "?speed=0", "--config",
                    os.path.join(SRC, "examples", "mdqd.yaml"), "--publish-url",
                    "file://" + out2 + "?mode=w", "--quiet"], capture_output=True)
    for fmt in ["ros2", "urdf", "fs100", "matrix", "easy_handeye"]:
        rc, out, e = run("--format", fmt, out2, prog=EMIT)
        ok(rc == 1 and out == "" and "too-few" in e and "no --format " + fmt in e,
           f"mdq-emit --format {fmt} on a too-few log: nothing printed, exit 1", (rc, out, e))

print(f"{'FAILED' if fails else 'ok'}: {fails} failure(s)")
sys.exit(1 if fails else 0)
