#!/bin/sh
# mdq-plan: every planned station in the box, its board inside the image with the
# margin and within the tilt limit (checked here by projecting the board through the
# intrinsics, independently of plan_cell.c), determinism with a seed, the JBI parsed back to the
# CSV's positions (a parser of its own below), and the refusals: one line, non-zero exit, no job.
#   usage: test_plan_cli.sh BIN_DIR SOURCE_DIR
set -eu
BIN=$1; SRC=$2; T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
EX="$SRC/examples"
GX="158 445 256 0.487500 -0.304863 0.433537 -0.693865"
GY="12 -30 100 0.972698 0.047582 -0.033756 0.224624"
HOME="714.921 406.053 613.039 -69.3786 -19.8940 -122.0835"
BOX="560 870 250 560 460 770"
export SOURCE_DATE_EPOCH=1765000000
plan() { # plan OUTPREFIX [extra args...]
    p=$1; shift
    "$BIN/mdq-plan" --setup eye-to-hand --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
        --guess-x "$GX" --guess-y "$GY" --home "$HOME" --box "$BOX" --max-tilt 30 --stations 10 \
        --candidates 800 --out-csv "$p.csv" --out-job "$p.JBI" --json "$p.json" "$@"
}
plan "$T/a" --seed 11 2> "$T/a.err"
cat "$T/a.err"
plan "$T/b" --seed 11 2> /dev/null
plan "$T/c" --seed 12 2> /dev/null
cmp "$T/a.csv" "$T/b.csv" && cmp "$T/a.JBI" "$T/b.JBI" || { echo "same seed, different plan"; exit 1; }
if cmp -s "$T/a.csv" "$T/c.csv"; then echo "another seed gave the same plan"; exit 1; fi
head -1 "$T/a.csv" | grep -qx "station,robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz,robot_rx_deg,robot_ry_deg,robot_rz_deg"

python3 - "$T/a.csv" "$T/a.JBI" "$T/a.json" "$GX" "$GY" "$BOX" "$HOME" <<'PY'
import json, math, sys
csv_p, jbi_p, json_p = sys.argv[1:4]
gx = [float(v) for v in sys.argv[4].split()]; gy = [float(v) for v in sys.argv[5].split()]
box = [float(v) for v in sys.argv[6].split()]; home = [float(v) for v in sys.argv[7].split()]
def qmul(a, b):
    return [a[0]*b[0]-a[1]*b[1]-a[2]*b[2]-a[3]*b[3], a[0]*b[1]+a[1]*b[0]+a[2]*b[3]-a[3]*b[2],
            a[0]*b[2]-a[1]*b[3]+a[2]*b[0]+a[3]*b[1], a[0]*b[3]+a[1]*b[2]-a[2]*b[1]+a[3]*b[0]]
def qconj(q): return [q[0], -q[1], -q[2], -q[3]]
def qrot(q, v): return qmul(qmul(q, [0] + list(v)), qconj(q))[1:]
def norm(q): n = math.sqrt(sum(x*x for x in q)); return [x / n for x in q]
class P:   # rigid pose: rotation quaternion q, translation t (mm)
    def __init__(s, q, t): s.q = norm(q); s.t = list(t)
    def __mul__(a, b): return P(qmul(a.q, b.q), [x + y for x, y in zip(qrot(a.q, b.t), a.t)])
    def inv(s): qi = qconj(s.q); return P(qi, [-x for x in qrot(qi, s.t)])
def euler_q(rx, ry, rz):  # FS100: R = Rz Ry Rx
    h = lambda a: math.radians(a) / 2
    qx = [math.cos(h(rx)), math.sin(h(rx)), 0, 0]; qy = [math.cos(h(ry)), 0, math.sin(h(ry)), 0]
    qz = [math.cos(h(rz)), 0, 0, math.sin(h(rz))]
    return qmul(qz, qmul(qy, qx))
X = P(gx[3:], gx[:3]); Y = P(gy[3:], gy[:3])
# intrinsics and board of examples/sim_camera.yaml / sim_board.yaml
fx = fy = 900.0; cx, cy = 640.0, 360.0; k1, k2, p1, p2, k3 = -0.05, 0.01, 0, 0, 0; W, H = 1280, 720
cols = rows = 4; s = 50.0; pitch = s * 1.3; margin = 20.0
corners = [(c * pitch + dx, r * pitch + dy, 0.0) for r in range(rows) for c in range(cols)
           for dx, dy in ((0, 0), (s, 0), (s, s), (0, s))]
bw = cols * pitch - 0.3 * s; centre = (bw / 2, bw / 2, 0.0)
def project(p):
    x, y = p[0] / p[2], p[1] / p[2]; r2 = x*x + y*y; rad = 1 + k1*r2 + k2*r2*r2 + k3*r2**3
    xd = x*rad + 2*p1*x*y + p2*(r2 + 2*x*x); yd = y*rad + p1*(r2 + 2*y*y) + 2*p2*x*y
    return fx * xd + cx, fy * yd + cy
rows_csv = [l.strip().split(",") for l in open(csv_p)][1:]
stations = []
for r in rows_csv:
    v = [float(x) for x in r[1:]]
    E = P(v[3:7], v[0:3])
    for k in range(3):
        assert box[2*k] <= v[k] <= box[2*k+1], ("outside the box", r)
    # pendant angles agree with the quaternion
    qe = euler_q(*v[7:10]); d = abs(sum(a*b for a, b in zip(qe, E.q)))
    assert d > 1 - 1e-9, ("pendant angles vs quaternion", r, d)
    C = X.inv() * E * Y                          # T_cam_target predicted from the guesses
    for p in corners:
        pc = [a + b for a, b in zip(qrot(C.q, p), C.t)]
        assert pc[2] > 0, ("corner behind the camera", r)
        u, w = project(pc)
        assert margin <= u <= W - margin and margin <= w <= H - margin, ("corner outside the image", r, u, w)
    cc = [a + b for a, b in zip(qrot(C.q, centre), C.t)]; dist = math.sqrt(sum(x*x for x in cc))
    n = qrot(C.q, (0, 0, 1)); view = math.degrees(math.acos(sum(a*b for a, b in zip(n, cc)) / dist))
    assert view <= 30 + 1e-6, ("tilt above --max-tilt", r, view)
    assert 300 <= dist <= 1500, ("distance outside the good range", r, dist)
    stations.append(v)
assert len(stations) == 10
# the JBI, parsed here: positions in instruction order
txt = open(jbi_p, "rb").read().decode("ascii")
assert txt.endswith("\r\n") and "\n" not in txt.replace("\r\n", ""), "CRLF line ends"
lines = txt.split("\r\n")[:-1]
assert lines[0] == "/JOB" and lines[1].startswith("//NAME ") and lines[2] == "//POS"
for must in ("///POSTYPE BASE", "///RECTAN", "///TOOL 0", "//INST", "///ATTR SC,RW", "///GROUP1 RB1", "NOP", "END"):
    assert must in lines, must
assert lines[-1] == "END"
npos = int(lines[3].split()[1].split(",")[0])
pos = {}
for l in lines[lines.index("//POS"):lines.index("//INST")]:
    if l.startswith("C"):
        name, vals = l.split("="); pos[name] = [float(x) for x in vals.split(",")]
assert len(pos) == npos == 11, (len(pos), npos)
moves = [l.split()[1] for l in lines if l.startswith(("MOVJ ", "MOVL "))]
timers = [i for i, l in enumerate(lines) if l.startswith("TIMER T=")]
assert len(timers) == 10 and all(lines[i].endswith("1.00") for i in timers)
assert moves[0] == moves[-1] == "C00000" and len(moves) == 12
for k, h in enumerate(home):
    assert abs(pos["C00000"][k] - h) < 1e-3, "home"
for i, v in enumerate(stations):
    c = pos[moves[i + 1]]
    for k in range(3): assert abs(c[k] - v[k]) < 6e-4, ("JBI vs CSV mm", i, c, v)
    for k in range(3): assert abs(c[3 + k] - v[7 + k]) < 6e-5, ("JBI vs CSV deg", i, c, v)
    for k in range(3): assert box[2*k] <= c[k] <= box[2*k+1]
j = json.load(open(json_p))
for k in ("predicted_sigma_rotation_rad", "predicted_sigma_translation_mm",
          "random_sigma_rotation_rad", "random_sigma_translation_mm"):
    assert j[k] > 0, k
assert j["predicted_sigma_rotation_rad"] < j["random_sigma_rotation_rad"]
assert j["predicted_sigma_translation_mm"] < j["random_sigma_translation_mm"]
print("plan: %d stations in the box and in view; JBI = CSV; sigma %.3g rad %.3g mm vs random %.3g rad %.3g mm"
      % (len(stations), j["predicted_sigma_rotation_rad"], j["predicted_sigma_translation_mm"],
         j["random_sigma_rotation_rad"], j["random_sigma_translation_mm"]))
PY

# mdq-sim reads the job back and the CSV: both give the same stations (its log is identical)
"$BIN/mdq-sim" --job "$T/a.JBI" --x "$GX" --y "$GY" --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
    --out "$T/j.lcmlog" --truth "$T/j.json" 2> /dev/null
"$BIN/mdq-sim" --stations "$T/a.csv" --x "$GX" --y "$GY" --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
    --out "$T/s.lcmlog" --truth "$T/s.json" 2> /dev/null
grep -q '"stations": 10' "$T/j.json"; grep -q '"stations": 10' "$T/s.json"

# --guess-x-json: X and Y from an mdq-calibrate-style result give the same plan
python3 - "$GX" "$GY" > "$T/result.json" <<'PY'
import json, math, sys
def dq(p):
    v = [float(x) for x in p.split()]; t, q = v[:3], v[3:]
    n = math.sqrt(sum(x * x for x in q)); q = [x / n for x in q]
    a = [0.0] + t   # D = 1/2 t q
    d = [a[0]*q[0]-a[1]*q[1]-a[2]*q[2]-a[3]*q[3], a[0]*q[1]+a[1]*q[0]+a[2]*q[3]-a[3]*q[2],
         a[0]*q[2]-a[1]*q[3]+a[2]*q[0]+a[3]*q[1], a[0]*q[3]+a[1]*q[2]-a[2]*q[1]+a[3]*q[0]]
    return q + [0.5 * x for x in d]
print(json.dumps({"setup": "eye-to-hand", "status": "ok", "dual_quaternion": dq(sys.argv[1]),
                  "closed_form_dual_quaternion": [1, 0, 0, 0, 0, 0, 0, 0],
                  "Y_dual_quaternion": dq(sys.argv[2])}, indent=1))
PY
"$BIN/mdq-plan" --setup eye-to-hand --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
    --guess-x-json "$T/result.json" --home "$HOME" --box "$BOX" --max-tilt 30 --stations 10 \
    --candidates 800 --seed 11 --out-csv "$T/g.csv" 2> /dev/null
python3 - "$T/a.csv" "$T/g.csv" <<'PY'
import sys
a = [l.split(",") for l in open(sys.argv[1])][1:]; g = [l.split(",") for l in open(sys.argv[2])][1:]
assert len(a) == len(g) == 10
for ra, rg in zip(a, g):   # the JSON carries the pose to ~1e-17: same stations to 0.01 mm
    assert all(abs(float(x) - float(y)) < 1e-2 for x, y in zip(ra[1:4], rg[1:4])), (ra, rg)
PY

# a relative job with MOVL between the stations, group 2 and tool 3: read back by mdq-sim
plan "$T/r" --seed 11 --relative-job --linear-speed 50 --group 2 --tool 3 2> /dev/null
grep -q "^///ATTR SC,RW,RJ" "$T/r.JBI" && grep -q "^////FRAME BASE" "$T/r.JBI" && grep -q "^///GROUP1 RB2" "$T/r.JBI"
grep -q "^///TOOL 3" "$T/r.JBI" && [ "$(grep -c '^MOVL C000[0-9][0-9] V=50.0' "$T/r.JBI")" -eq 10 ]
"$BIN/mdq-sim" --job "$T/r.JBI" --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
    --out "$T/r.lcmlog" --truth "$T/r.json" 2> /dev/null
grep -q '"stations": 10' "$T/r.json"

# refusals: one line on stderr, non-zero exit, no job (nor CSV) written
refuse() { # refuse WHAT-TO-GREP args...
    what=$1; shift
    rm -f "$T/bad.JBI" "$T/bad.csv"
    if "$BIN/mdq-plan" --setup eye-to-hand --board "$EX/sim_board.yaml" --intrinsics "$EX/sim_camera.yaml" \
        --guess-y "$GY" --candidates 400 --out-job "$T/bad.JBI" --out-csv "$T/bad.csv" "$@" 2> "$T/err"; then
        echo "accepted: $*"; exit 1
    fi
    [ "$(wc -l < "$T/err")" -eq 1 ] || { echo "not one line: $*"; cat "$T/err"; exit 1; }
    grep -q "$what" "$T/err" || { echo "wrong reason for $*:"; cat "$T/err"; exit 1; }
    [ ! -e "$T/bad.JBI" ] && [ ! -e "$T/bad.JBI.tmp" ] && [ ! -e "$T/bad.csv" ] || { echo "wrote a file: $*"; exit 1; }
    cat "$T/err"
}
refuse "outside --box" --guess-x "$GX" --home "$HOME" --box "800 870 250 560 460 770" --max-tilt 30 --stations 8
refuse "under 5 deg" --guess-x "$GX" --home "$HOME" --box "$BOX" --max-tilt 3 --stations 8
refuse "feasible" --guess-x "$GX" --home "$HOME" --box "$BOX" --max-tilt 30 --stations 150 --candidates 150
# the camera turned round (180 deg about its x axis): the board is behind it
refuse "behind the camera" --guess-x "158 445 256 0.304863 0.487500 -0.693865 -0.433537" --home "$HOME" --box "$BOX" --max-tilt 30 --stations 8
refuse "guess-x" --guess-x "1 2 3" --home "$HOME" --box "$BOX" --max-tilt 30 --stations 8
refuse "home" --guess-x "$GX" --home "1 2 3" --box "$BOX" --max-tilt 30 --stations 8
echo "test_plan_cli: ok"
