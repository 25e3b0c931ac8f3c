#!/usr/bin/env python3
"""The real ETH streams in tests/data/ethz_robot_arm_real (t s, x y z m, qx qy qz qw) as the
robot and camera CSVs mdq-calibrate --robot/--camera read (stamp_us, mm, w-first quaternion).
Camera rows are the camera in the target frame, as recorded (tests then pass --invert-cam).
usage: eth_csv.py DATA_DIR OUT_DIR [--normalise]  -> OUT_DIR/robot.csv, OUT_DIR/cam.csv
--normalise: quaternions rescaled to unit norm and printed with 12 decimals; without it the
recorded digits are copied as they are."""
import sys

ROBOT = "robot_arm_complete_bag_color_and_ir_base_link_sr300_hinge.csv"
CAMERA = "robot_arm_complete_bag_color_and_ir_target_ir.csv"


def conv(src, dst, pre, normalise):
    with open(src) as f, open(dst, "w") as o:
        o.write(f"stamp_us,{pre}_x,{pre}_y,{pre}_z,{pre}_qw,{pre}_qx,{pre}_qy,{pre}_qz\n")
        for line in f:
            v = [x.strip() for x in line.split(",")]
            if len(v) != 8:
                continue
            head = (round(float(v[0]) * 1e6), float(v[1]) * 1000, float(v[2]) * 1000,
                    float(v[3]) * 1000)
            if normalise:
                q = [float(v[7]), float(v[4]), float(v[5]), float(v[6])]
                n = sum(x * x for x in q) ** 0.5
                o.write("%d,%.6f,%.6f,%.6f,%.12f,%.12f,%.12f,%.12f\n" % (*head, *[x / n for x in q]))
            else:
                o.write("%d,%.6f,%.6f,%.6f,%s,%s,%s,%s\n" % (*head, v[7], v[4], v[5], v[6]))


def main(argv):
    if len(argv) not in (3, 4) or (len(argv) == 4 and argv[3] != "--normalise"):
        sys.exit("usage: eth_csv.py DATA_DIR OUT_DIR [--normalise]")
    d, w, norm = argv[1], argv[2], len(argv) == 4
    conv(f"{d}/{ROBOT}", f"{w}/robot.csv", "robot", norm)
    conv(f"{d}/{CAMERA}", f"{w}/cam.csv", "cam", norm)


if __name__ == "__main__":
    main(sys.argv)
