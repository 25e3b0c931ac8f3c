#!/usr/bin/env python3
"""trust_pairs.py - CSV inputs for the trust CLI tests (tests/test_trust_cli.sh).

Pure Python, its own quaternion maths (independent of libmdq), fixed seeds.

  trust_pairs.py synth --setup S --n N [--max-angle RAD] [--noise RAD] [--seed K]
                       [--robot-scale F] [--cam-scale F] [--invert-robot] [--invert-cam]
        random stations with a known X, Y (printed as '# truth X qw qx qy qz x y z' on the
        first line); camera noise: rotation N(0, noise) per axis, translation
        N(0, 100 * noise) mm per axis. Columns: mdq-calibrate's names, millimetres times
        the given scale per side; --invert-* writes the inverse pose on that side.
  trust_pairs.py eth ROBOT.csv CAMERA.csv [--every K] [--offset-us US]
        the real ETH streams (t x y z qx qy qz qw, s, m, scalar last) paired: every K-th
        camera pose with the hand pose interpolated (slerp, linear) at camera time +
        offset; metres as in the files, camera poses as recorded (camera-in-target).
"""
import math
import random
import sys


def qmul(a, b):
    return [a[0]*b[0] - a[1]*b[1] - a[2]*b[2] - a[3]*b[3],
            a[0]*b[1] + a[1]*b[0] + a[2]*b[3] - a[3]*b[2],
            a[0]*b[2] - a[1]*b[3] + a[2]*b[0] + a[3]*b[1],
            a[0]*b[3] + a[1]*b[2] - a[2]*b[1] + a[3]*b[0]]


def qconj(a):
    return [a[0], -a[1], -a[2], -a[3]]


def qrot(q, v):
    return qmul(qmul(q, [0.0] + list(v)), qconj(q))[1:]


def qexp(w):
    th = math.sqrt(sum(x * x for x in w))
    if th < 1e-15:
        return [1.0, 0.5 * w[0], 0.5 * w[1], 0.5 * w[2]]
    s = math.sin(0.5 * th) / th
    return [math.cos(0.5 * th), s * w[0], s * w[1], s * w[2]]


def pmul(a, b):  # poses (q, t): a * b
    return (qmul(a[0], b[0]), [x + y for x, y in zip(qrot(a[0], b[1]), a[1])])


def pinv(a):
    qi = qconj(a[0])
    return (qi, [-x for x in qrot(qi, a[1])])


def rand_axis(rng):
    while True:
        a = [rng.uniform(-1, 1) for _ in range(3)]
        n = math.sqrt(sum(x * x for x in a))
        if 0.1 < n <= 1.0:
            return [x / n for x in a]


def rand_pose(rng, max_angle, max_t):
    ax = rand_axis(rng)
    ang = rng.uniform(0, max_angle)
    return (qexp([ang * x for x in ax]), [rng.uniform(-max_t, max_t) for _ in range(3)])


HEADER = "robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz," \
         "cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz"


def row(E, C, rs=1.0, cs=1.0):
    f = lambda v: "%.9f" % v
    return ",".join([f(x * rs) for x in E[1]] + [f(x) for x in E[0]] +
                    [f(x * cs) for x in C[1]] + [f(x) for x in C[0]])


def synth(args):
    opt = {"--setup": "eye-to-hand", "--n": "20", "--max-angle": "1.5", "--noise": "0",
           "--seed": "1", "--robot-scale": "1", "--cam-scale": "1"}
    flags = set()
    i = 0
    while i < len(args):
        if args[i] in ("--invert-robot", "--invert-cam"):
            flags.add(args[i]); i += 1
        else:
            opt[args[i]] = args[i + 1]; i += 2
    rng = random.Random(int(opt["--seed"]))
    n, noise = int(opt["--n"]), float(opt["--noise"])
    X = rand_pose(rng, math.pi, 300.0)
    Y = rand_pose(rng, math.pi, 300.0)
    base = rand_pose(rng, math.pi, 0.0)
    print("# truth X %s" % " ".join("%.12f" % v for v in X[0] + X[1]))
    print(HEADER)
    for _ in range(n):
        d = rand_pose(rng, float(opt["--max-angle"]), 400.0)
        E = (qmul(base[0], d[0]), [x + y for x, y in zip(d[1], [300.0, 200.0, 500.0])])
        if opt["--setup"] == "eye-to-hand":      # C = X^-1 E Y
            C = pmul(pmul(pinv(X), E), Y)
        else:                                     # C = X^-1 E^-1 Y
            C = pmul(pmul(pinv(X), pinv(E)), Y)
        if noise > 0:
            C = (qmul(C[0], qexp([rng.gauss(0, noise) for _ in range(3)])),
                 [x + rng.gauss(0, 100.0 * noise) for x in C[1]])
        if "--invert-robot" in flags:
            E = pinv(E)
        if "--invert-cam" in flags:
            C = pinv(C)
        print(row(E, C, float(opt["--robot-scale"]), float(opt["--cam-scale"])))


def load(path):
    out = []
    for line in open(path):
        p = line.replace(",", " ").split()
        try:
            v = [float(x) for x in p]
        except ValueError:
            continue
        if len(v) != 8:
            continue
        q = [v[7], v[4], v[5], v[6]]
        n = math.sqrt(sum(x * x for x in q))
        out.append((v[0], ([x / n for x in q], v[1:4])))
    return out


def slerp(a, b, u):
    d = sum(x * y for x, y in zip(a, b))
    if d < 0:
        b, d = [-x for x in b], -d
    if d > 0.9995:
        q = [x + u * (y - x) for x, y in zip(a, b)]
    else:
        th = math.acos(d)
        q = [(math.sin((1 - u) * th) * x + math.sin(u * th) * y) / math.sin(th)
             for x, y in zip(a, b)]
    n = math.sqrt(sum(x * x for x in q))
    return [x / n for x in q]


def eth(args):
    robot, cam = load(args[0]), load(args[1])
    every, offset = 20, -16000.0
    i = 2
    while i < len(args):
        if args[i] == "--every":
            every = int(args[i + 1])
        elif args[i] == "--offset-us":
            offset = float(args[i + 1])
        i += 2
    print(HEADER)
    k = 0
    for idx in range(0, len(cam), every):
        t, C = cam[idx]
        tr = t + offset * 1e-6
        while k + 1 < len(robot) and robot[k + 1][0] < tr:
            k += 1
        if k + 1 >= len(robot) or robot[k][0] > tr or robot[k + 1][0] - robot[k][0] > 0.05:
            continue
        (t0, a), (t1, b) = robot[k], robot[k + 1]
        u = (tr - t0) / (t1 - t0)
        E = (slerp(a[0], b[0], u), [x + u * (y - x) for x, y in zip(a[1], b[1])])
        print(row(E, C))


if __name__ == "__main__":
    {"synth": synth, "eth": eth}[sys.argv[1]](sys.argv[2:])
