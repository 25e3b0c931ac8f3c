#!/usr/bin/env python3
"""The real ETH streams in tests/data/ethz_robot_arm_real (t s, x y z m, qx qy qz qw) as the
robot and camera CSVs mdq-calibrate --robot/--camera read (stamp_us, mm, w-first quaternion).
Camera rows are the camera in the target frame, as recorded (tests then pass --invert-cam).
One conversion for test_pair_offline_eth, test_mdq_record and test_mdqd_pair_eth.
usage: eth_csv.py DATA_DIR OUT_DIR [--normalise] [--robot-q MODE] [--camera-q MODE]
                  [--camera-every N] [--inverted-camera]
  -> OUT_DIR/robot.csv, OUT_DIR/cam.csv (and OUT_DIR/cam_inv.csv)
MODE of the quaternion columns: raw (the recorded digits copied as they are, the default),
fixed (the recorded values printed with 12 decimals), unit (rescaled to unit norm, printed with
12 decimals); --normalise = --robot-q unit --camera-q unit.
--camera-every N: only every N-th camera row (the first, the N+1-th, ...).
--inverted-camera: also OUT_DIR/cam_inv.csv, the same camera rows inverted (T_cam_target, from
the quaternion as --camera-q gives it), printed with 6 / 12 decimals."""
import argparse

ROBOT = "robot_arm_complete_bag_color_and_ir_base_link_sr300_hinge.csv"
CAMERA = "robot_arm_complete_bag_color_and_ir_target_ir.csv"
MODES = ("raw", "fixed", "unit")


def qmul(a, b):
    return [a[0]*b[0]-a[1]*b[1]-a[2]*b[2]-a[3]*b[3], a[0]*b[1]+a[1]*b[0]+a[2]*b[3]-a[3]*b[2],
            a[0]*b[2]-a[1]*b[3]+a[2]*b[0]+a[3]*b[1], a[0]*b[3]+a[1]*b[2]-a[2]*b[1]+a[3]*b[0]]


def header(pre):
    return f"stamp_us,{pre}_x,{pre}_y,{pre}_z,{pre}_qw,{pre}_qx,{pre}_qy,{pre}_qz\n"


def conv(src, dst, pre, mode, every=1, inv_dst=None):
    with open(src) as f, open(dst, "w") as o:
        oi = open(inv_dst, "w") if inv_dst else None
        o.write(header(pre))
        if oi:
            oi.write(header(pre))
        k = -1
        for line in f:
            v = [x.strip() for x in line.split(",")]
            if len(v) != 8:
                continue
            k += 1
            if k % every:
                continue
            t, p = round(float(v[0]) * 1e6), [float(x) * 1000 for x in v[1:4]]
            q = [float(v[7]), float(v[4]), float(v[5]), float(v[6])]
            if mode == "unit":
                n = sum(x * x for x in q) ** 0.5
                q = [x / n for x in q]
            if mode == "raw":
                o.write("%d,%.6f,%.6f,%.6f,%s,%s,%s,%s\n" % (t, *p, v[7], v[4], v[5], v[6]))
            else:
                o.write("%d,%.6f,%.6f,%.6f,%.12f,%.12f,%.12f,%.12f\n" % (t, *p, *q))
            if oi:
                qi = [q[0], -q[1], -q[2], -q[3]]            # T_cam_target = T_target_cam^-1
                ti = qmul(qmul(qi, [0.0] + p), q)[1:]
                oi.write("%d,%.6f,%.6f,%.6f,%.12f,%.12f,%.12f,%.12f\n" % (t, *[-x for x in ti], *qi))
        if oi:
            oi.close()


def main():
    ap = argparse.ArgumentParser(usage="eth_csv.py DATA_DIR OUT_DIR [--normalise] [--robot-q MODE] "
                                       "[--camera-q MODE] [--camera-every N] [--inverted-camera]")
    ap.add_argument("data_dir")
    ap.add_argument("out_dir")
    ap.add_argument("--normalise", action="store_true")
    ap.add_argument("--robot-q", choices=MODES)
    ap.add_argument("--camera-q", choices=MODES)
    ap.add_argument("--camera-every", type=int, default=1)
    ap.add_argument("--inverted-camera", action="store_true")
    a = ap.parse_args()
    if a.camera_every < 1:
        ap.error("--camera-every must be >= 1")
    default = "unit" if a.normalise else "raw"
    d, w = a.data_dir, a.out_dir
    conv(f"{d}/{ROBOT}", f"{w}/robot.csv", "robot", a.robot_q or default)
    conv(f"{d}/{CAMERA}", f"{w}/cam.csv", "cam", a.camera_q or default, a.camera_every,
         f"{w}/cam_inv.csv" if a.inverted_camera else None)


if __name__ == "__main__":
    main()
