"""Tests of the Python package (python/mdq), run by ctest (tests/python.cmake).

Environment (set by tests/python.cmake): PYTHONPATH = python/, MDQ_LIBRARY = the built
libmdqpy.so, MDQ_CALIBRATE = build/bin/mdq-calibrate, MDQ_JHU_CSV, MDQ_BUILD_DIR and
MDQ_CMAKE (for the install check).
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest
import warnings

import numpy as np

import mdq

CALIBRATE = os.environ.get("MDQ_CALIBRATE", "build/bin/mdq-calibrate")
JHU = os.environ.get("MDQ_JHU_CSV", "examples/jhu_pairs.csv")
RTOL = 1e-9
ATOL = 1e-12   # for values that are exactly 0 on one side (e.g. the matrix's bottom row)


# ------------------------------------------------------- independent maths (numpy) ----
def rot_from_q(q):
    """3x3 of a unit quaternion [w, x, y, z] (the textbook formula, not libmdq's)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def rot_from_vec(v):
    """Rodrigues: rotation by |v| about v."""
    v = np.asarray(v, dtype=float)
    a = np.linalg.norm(v)
    if a < 1e-300:
        return np.eye(3)
    k = v / a
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K


def angle_between(Ra, Rb):
    c = (np.trace(Ra.T @ Rb) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, c)))


def homog(R, t):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T


def random_q(rng):
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def random_pose(rng, scale_mm=500.0):
    return homog(rot_from_q(random_q(rng)), rng.uniform(-scale_mm, scale_mm, 3))


def read_jhu(path=JHU):
    """The CSV's rows as (line number, dict of floats), as mdq-calibrate reads them."""
    rows, header = [], None
    with open(path) as f:
        for line_no, raw in enumerate(f, start=1):
            s = raw.strip()
            if not s or s.startswith("#"):
                continue
            cells = s.split(",")
            if header is None:
                header = cells
                continue
            rows.append((line_no, dict(zip(header, map(float, cells)))))
    return rows


def assert_same(tc, ref, got, path="$"):
    """Every field of mdq-calibrate's JSON equal in the Result: strings and booleans exactly,
    numbers within RTOL relative."""
    if isinstance(got, np.ndarray):
        got = got.tolist()
    if isinstance(ref, dict):
        tc.assertIsInstance(got, dict, path)
        tc.assertEqual(sorted(ref), sorted(got), path + ": field names")
        for k in ref:
            assert_same(tc, ref[k], got[k], f"{path}.{k}")
    elif isinstance(ref, list):
        tc.assertIsInstance(got, list, path)
        tc.assertEqual(len(ref), len(got), path + ": length")
        for i, (a, b) in enumerate(zip(ref, got)):
            assert_same(tc, a, b, f"{path}[{i}]")
    elif isinstance(ref, bool) or ref is None or isinstance(ref, str):
        tc.assertEqual(ref, got, path)
    else:
        tc.assertNotIsInstance(got, (bool, str, type(None)), path)
        tol = RTOL * max(abs(ref), abs(got)) + ATOL
        tc.assertLessEqual(abs(ref - got), tol, f"{path}: cli {ref!r} python {got!r}")


# --------------------------------------------------------------------- the tests ----
class TestAgainstCli(unittest.TestCase):
    """mdq.calibrate gives mdq-calibrate's JSON on the real jhu pairs, field by field."""

    @classmethod
    def setUpClass(cls):
        rows = read_jhu()
        cls.lines = [ln for ln, _ in rows]
        # (q, t) pairs, q w-first: the CSV's numbers exactly as mdq-calibrate reads them
        cls.E = [([r["robot_q" + c] for c in "wxyz"], [r["robot_" + c] for c in "xyz"])
                 for _, r in rows]
        cls.C = [([r["cam_q" + c] for c in "wxyz"], [r["cam_" + c] for c in "xyz"])
                 for _, r in rows]
        # the same poses as 4x4 matrices, in metres (as a ROS user would have them)
        cls.E44 = np.array([mdq.DQ.from_qt(q, t).matrix() for q, t in cls.E])
        cls.C44 = np.array([mdq.DQ.from_qt(q, t).matrix() for q, t in cls.C])

    def cli(self, *args):
        p = subprocess.run([CALIBRATE, "--units", "m", "--input", JHU, *args],
                           capture_output=True, text=True)
        self.assertIn(p.returncode, (0, 3), p.stderr)
        return json.loads(p.stdout), p.returncode

    def check(self, cli_args, **kw):
        ref, code = self.cli(*cli_args)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            got = mdq.calibrate(self.E, self.C, units="m", lines=self.lines, **kw)
        assert_same(self, ref, dict(got))
        self.assertEqual(got.exit_code, code)
        self.assertEqual(any(issubclass(w.category, mdq.CalibrationWarning) for w in caught),
                         code == 3)
        return ref, got

    def test_default_refined(self):
        ref, got = self.check([])
        # the shipped pairs carry a 0.64 % camera scale: the judge's default check says weak
        self.assertEqual(got.status, "weak")
        self.assertIn("camera translations are 0.64 %", got.message)
        self.assertEqual(got["status"], got.status)
        self.assertGreater(len(ref["samples_detail"]), 40)
        self.assertEqual(got.transform, "T_robot_cam")
        np.testing.assert_allclose(got.X.matrix(), np.array(ref["matrix"]), rtol=0, atol=1e-9)
        np.testing.assert_allclose(got.X_matrix("m")[:3, 3],
                                   np.array(ref["translation_mm"]) / 1000, rtol=1e-12)
        self.assertIsNotNone(got.Y)
        self.assertEqual(got.diagnosis.convention, "given")
        self.assertEqual([d.line for d in got.samples_detail if d.outlier], got.rejected_lines)
        self.assertTrue(got.usable)

    def test_closed_form(self):
        self.check(["--method", "mdq", "--iterations", "3"], method="mdq", iterations=3)

    def test_outliers_off(self):
        ref, got = self.check(["--outliers", "off"], outliers=False)
        self.assertEqual(got.rejected_lines, [])

    def test_wrong_setup_is_inconsistent(self):
        # the jhu data are eye-to-hand: eye-in-hand must be refused by the same judge
        ref, got = self.check(["--setup", "eye-in-hand"], setup="eye-in-hand")
        self.assertEqual(got.status, "inconsistent")
        self.assertFalse(got.usable)

    def test_matrices_in_metres_give_the_same_x(self):
        got = mdq.calibrate(self.E44, self.C44, units="m")
        ref, _ = self.cli()
        np.testing.assert_allclose(got.dual_quaternion, ref["dual_quaternion"], rtol=1e-9,
                                   atol=1e-9)
        self.assertEqual(got.samples_detail[0].keys(), {"index", "rotation_rad",
                                                        "translation_mm", "outlier",
                                                        "holdout_rotation_deg",
                                                        "holdout_translation_mm",
                                                        "holdout_predicted_mm"})
        # (R, t) pairs too
        rt = [(T[:3, :3], T[:3, 3]) for T in self.E44]
        got2 = mdq.calibrate(rt, list(self.C44), units="m")
        np.testing.assert_allclose(got2.dual_quaternion, got.dual_quaternion, rtol=1e-9,
                                   atol=1e-9)

    def test_inverted_inputs(self):
        # poses given the other way round (T_ee_robot, T_target_cam) with invert_* flags:
        # the same X, and the JSON says what was inverted
        ref = mdq.calibrate(self.E44, self.C44, units="m")
        inv = np.linalg.inv
        got = mdq.calibrate([inv(T) for T in self.E44], [inv(T) for T in self.C44], units="m",
                            invert_robot=True, invert_cam=True)
        self.assertTrue(got.invert_robot and got.invert_cam)
        self.assertEqual(got.status, ref.status)
        np.testing.assert_allclose(got.dual_quaternion, ref.dual_quaternion, rtol=1e-7,
                                   atol=1e-7)


GEN_FOUR_AXIS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts",
                             "gen-four-axis")


class TestFourAxis(unittest.TestCase):
    """Four-axis robots (scripts/gen-four-axis: every rotation about one axis): dof, fix_axis,
    touch give mdq-calibrate's JSON for --dof, --fix-axis, --touch field by field (the same
    judge), and are refused where mdq-calibrate refuses them."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.data = {}
        for setup in ("eye-to-hand", "eye-in-hand"):
            csv = os.path.join(cls.tmp.name, setup + ".csv")
            truth = os.path.join(cls.tmp.name, setup + ".json")
            with open(csv, "w") as f:
                subprocess.run([sys.executable, "-B", GEN_FOUR_AXIS, "--setup", setup, "--n",
                                "20", "--seed", "3", "--tilt-deg", "12", "--truth", truth],
                               stdout=f, check=True)
            rows = read_jhu(csv)
            E = [([r["robot_q" + c] for c in "wxyz"], [r["robot_" + c] for c in "xyz"])
                 for _, r in rows]
            C = [([r["cam_q" + c] for c in "wxyz"], [r["cam_" + c] for c in "xyz"])
                 for _, r in rows]
            with open(truth) as f:
                cls.data[setup] = (csv, [ln for ln, _ in rows], E, C, json.load(f))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def check(self, setup, cli_args, **kw):
        """mdq-calibrate with cli_args and mdq.calibrate with kw on the same data: the same
        JSON, exit code, warning; returns the Result (CalibrationError's for exit 1)."""
        csv, lines, E, C, _ = self.data[setup]
        p = subprocess.run([CALIBRATE, "--setup", setup, "--input", csv, *cli_args],
                           capture_output=True, text=True)
        self.assertIn(p.returncode, (0, 1, 3), p.stderr)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                got = mdq.calibrate(E, C, setup=setup, lines=lines, **kw)
            except mdq.CalibrationError as e:
                got = e.result
                self.assertEqual(p.returncode, 1)
        assert_same(self, json.loads(p.stdout), dict(got))
        self.assertEqual(got.exit_code, p.returncode)
        self.assertEqual(any(issubclass(w.category, mdq.CalibrationWarning) for w in caught),
                         p.returncode == 3)
        return got

    def test_partial_without_a_measurement(self):
        for setup in ("eye-to-hand", "eye-in-hand"):
            r = self.check(setup, [])
            self.assertEqual((r.status, r.dof, r.fixed_by), ("partial", 4, None))
            self.assertFalse(r.usable)
            self.assertIsInstance(r.rotation_axis, np.ndarray)
            np.testing.assert_allclose(r.rotation_axis, self.data[setup][4]["rotation_axis"],
                                       atol=1e-3)
            self.assertIn("not observable", r.message)
            self.assertEqual(r.unobservable, "X translation along rotation_axis"
                             if setup == "eye-to-hand" else "X translation along the tool axis")
            # dof=4 says so: the same result
            self.assertEqual(self.check(setup, ["--dof", "4"], dof=4).status, "partial")

    def test_fix_axis(self):
        truth = self.data["eye-to-hand"][4]
        y = truth["y_axis_component_mm"]
        r = self.check("eye-to-hand", ["--fix-axis", f"Y={y!r}", "--fix-axis-sigma-mm", "0.5"],
                       fix_axis=("Y", y), fix_axis_sigma_mm=0.5)
        self.assertEqual((r.status, r.fixed_by, r.fixed_value_mm), ("ok", "fix-axis", y))
        self.assertTrue(r.usable)
        err = np.linalg.norm(r.X.t - np.array(truth["X_translation_mm"]))
        self.assertLess(err, 3 * r.sigma_translation_mm)
        # the "X=MM" spelling is the same measurement
        x = truth["x_axis_component_mm"]
        a = self.check("eye-to-hand", ["--fix-axis", f"X={x!r}"], fix_axis=f"X={x!r}")
        b = mdq.calibrate(*self.data["eye-to-hand"][2:4], lines=self.data["eye-to-hand"][1],
                          fix_axis=("X", x))
        assert_same(self, json.loads(a.json), dict(b))
        self.assertAlmostEqual(a.x_axis_component_mm, x, places=6)

    def test_touch_eye_in_hand(self):
        truth = self.data["eye-in-hand"][4]
        o = np.array(truth["Y_translation_mm"]) + [0.3, -0.2, 0.25]
        r = self.check("eye-in-hand", ["--touch", " ".join(map(repr, o)),
                                       "--touch-sigma-mm", "0.4"],
                       touch=o, touch_sigma_mm=0.4)
        self.assertEqual((r.status, r.fixed_by), ("ok", "touch"))
        np.testing.assert_allclose(r.touch_mm, o, rtol=0, atol=1e-9)
        self.assertIsNotNone(r.touch_disagreement_mm)
        err = np.linalg.norm(r.X.t - np.array(truth["X_translation_mm"]))
        self.assertLess(err, 3 * r.sigma_translation_mm)

    def test_fix_axis_on_six_axis_data(self):
        # the judge refuses it (status failed, no X), as mdq-calibrate does (exit 1)
        rows = read_jhu()
        E = [([r["robot_q" + c] for c in "wxyz"], [r["robot_" + c] for c in "xyz"])
             for _, r in rows]
        C = [([r["cam_q" + c] for c in "wxyz"], [r["cam_" + c] for c in "xyz"])
             for _, r in rows]
        with self.assertRaises(mdq.CalibrationError) as cm:
            mdq.calibrate(E, C, units="m", fix_axis=("X", 3.0))
        e = cm.exception
        self.assertEqual((e.status, e.result.dof), ("failed", 6))
        self.assertIsNone(e.result.dual_quaternion)
        self.assertIn("more than one axis", str(e))
        p = subprocess.run([CALIBRATE, "--units", "m", "--input", JHU, "--fix-axis", "X=3"],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 1)
        self.assertEqual(json.loads(p.stdout)["message"], e.result.message)

    def test_refused(self):
        E, C = self.data["eye-in-hand"][2:4]
        E2, C2 = self.data["eye-to-hand"][2:4]
        cases = [
            (dict(touch=(1, 2, 3)), E2, C2, "eye-to-hand", "touch is for eye-in-hand"),
            (dict(fix_axis=("Z", 3)), E, C, "eye-in-hand", "is not X=MM or Y=MM"),
            (dict(fix_axis="X="), E, C, "eye-in-hand", "is not X=MM or Y=MM"),
            (dict(fix_axis=("X", float("nan"))), E, C, "eye-in-hand", "is not X=MM"),
            (dict(fix_axis=("X", 1e9)), E, C, "eye-in-hand", "is not X=MM"),
            (dict(fix_axis=("X", "abc")), E, C, "eye-in-hand", "expected a number"),
            (dict(fix_axis=3.0), E, C, "eye-in-hand", "expected (\"X\" or \"Y\", mm)"),
            (dict(touch=(1, 2)), E, C, "eye-in-hand", "got 2 numbers"),
            (dict(touch=5), E, C, "eye-in-hand", "expected (x, y, z)"),
            (dict(touch=(1, 2, 3), fix_axis=("X", 1)), E, C, "eye-in-hand", "not both"),
            (dict(dof=5), E, C, "eye-in-hand", "bad dof"),
            (dict(dof=True), E, C, "eye-in-hand", "dof: expected"),
            (dict(dof=6, fix_axis=("X", 1)), E, C, "eye-in-hand", "not with dof=6"),
            (dict(dof=4, method="mdq"), E, C, "eye-in-hand", "need method=\"refined\""),
            (dict(fix_axis=("X", 1), fix_axis_sigma_mm=-1), E, C, "eye-in-hand",
             "bad fix_axis_sigma_mm"),
            (dict(fix_axis_sigma_mm=1), E, C, "eye-in-hand", "goes with fix_axis"),
            (dict(fix_axis=("X", 1), touch_sigma_mm=1), E, C, "eye-in-hand",
             "goes with touch"),
        ]
        for kw, e, c, setup, want in cases:
            with self.subTest(kw=kw):
                with self.assertRaises(mdq.Error) as cm:
                    mdq.calibrate(e, c, setup=setup, **kw)
                self.assertNotIsInstance(cm.exception, mdq.CalibrationError)
                self.assertIn(want, str(cm.exception))
                self.assertNotIn("\n", str(cm.exception))
        # mdq-calibrate refuses a touch eye-to-hand too (a usage error, exit 2)
        p = subprocess.run([CALIBRATE, "--input", self.data["eye-to-hand"][0], "--touch",
                            "1 2 3"], capture_output=True, text=True)
        self.assertEqual((p.returncode, p.stdout), (2, ""))


class TestReadmeExample(unittest.TestCase):
    """python/example_jhu.py (docs/python.md's example) runs and prints mdq-calibrate's X."""

    def test_example(self):
        here = os.path.dirname(os.path.abspath(__file__))
        example = os.path.join(here, "..", "python", "example_jhu.py")
        p = subprocess.run([sys.executable, "-B", example, JHU], capture_output=True,
                           text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        lines = p.stdout.splitlines()
        self.assertTrue(lines[0].startswith("weak - camera translations are 0.64 %"), lines)
        self.assertIn(" - 42 samples", lines[0])
        ros = [float(v) for v in lines[-2].split(":")[1].split()]
        ref = json.loads(subprocess.run([CALIBRATE, "--units", "m", "--input", JHU],
                                        capture_output=True, text=True).stdout)
        np.testing.assert_allclose(ros[:3], np.array(ref["translation_mm"]) / 1000, atol=1e-6)
        q = ref["rotation_quaternion"]
        np.testing.assert_allclose(ros[3:], [q[1], q[2], q[3], q[0]], atol=1e-6)


    def test_four_axis_example(self):
        here = os.path.dirname(os.path.abspath(__file__))
        example = os.path.join(here, "..", "python", "example_four_axis.py")
        with tempfile.TemporaryDirectory() as tmp:
            csv = os.path.join(tmp, "eih.csv")
            with open(csv, "w") as f:
                subprocess.run([sys.executable, "-B", GEN_FOUR_AXIS, "--setup", "eye-in-hand",
                                "--n", "20", "--seed", "3"], stdout=f, check=True)
            p = subprocess.run([sys.executable, "-B", example, csv], capture_output=True,
                               text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        lines = p.stdout.splitlines()
        self.assertTrue(lines[0].startswith("partial dof 4"), lines)
        self.assertTrue(lines[1].startswith("ok fixed by touch"), lines)
        self.assertTrue(lines[3].startswith("ok fixed by fix-axis"), lines)
        self.assertTrue(lines[4].startswith("refused: touch is for eye-in-hand"), lines)


class TestSynthetic(unittest.TestCase):
    """Random cells with a known X: the error is within the reported sigma."""

    def run_trials(self, setup, trials=12, n=15, rot_noise=2e-3, trans_noise=0.3):
        rng = np.random.default_rng(12 if setup == "eye-to-hand" else 13)
        z_rot, z_trans = [], []
        for _ in range(trials):
            X, Y = random_pose(rng), random_pose(rng, 200.0)
            E, C = [], []
            for _ in range(n):
                Ei = random_pose(rng, 800.0)
                # eye-to-hand: E Y = X C -> C = X^-1 E Y; eye-in-hand: E X C = Y
                Ci = (np.linalg.inv(X) @ Ei @ Y if setup == "eye-to-hand"
                      else np.linalg.inv(Ei @ X) @ Y)
                Ci = Ci @ homog(rot_from_vec(rng.normal(0, rot_noise, 3)),
                                rng.normal(0, trans_noise, 3))
                E.append(Ei)
                C.append(Ci)
            r = mdq.calibrate(np.array(E), np.array(C), setup=setup)
            self.assertEqual(r.status, "ok", r.message)
            self.assertEqual(r.transform, "T_robot_cam" if setup == "eye-to-hand" else "T_ee_cam")
            Xe = r.X.matrix()
            e_rot = angle_between(Xe[:3, :3], X[:3, :3])
            e_trans = np.linalg.norm(Xe[:3, 3] - X[:3, 3])
            self.assertLess(e_rot, 4 * r.sigma_rotation_rad)
            self.assertLess(e_trans, 4 * r.sigma_translation_mm)
            z_rot.append((e_rot / r.sigma_rotation_rad) ** 2)
            z_trans.append((e_trans / r.sigma_translation_mm) ** 2)
        # sigma is the expected RMS error: (error / sigma)^2 averages ~1, not ~0 (a sigma
        # inflated 10x would pass the 4-sigma bound above every time)
        for z in (z_rot, z_trans):
            self.assertGreater(np.mean(z), 0.15)
            self.assertLess(np.mean(z), 4.0)

    def test_eye_to_hand(self):
        self.run_trials("eye-to-hand")

    def test_eye_in_hand(self):
        self.run_trials("eye-in-hand")


class TestDQ(unittest.TestCase):
    """Round trips 4x4 <-> DQ <-> (R, t) <-> x y z qx qy qz qw on random rotations."""

    def rotations(self):
        rng = np.random.default_rng(7)
        qs = [random_q(rng) for _ in range(1000)]
        # identity, tiny, half turns (w = 0) and near half turns
        qs += [np.array([1.0, 0, 0, 0]), np.array([1.0, 1e-9, -2e-9, 0]),
               np.array([0.0, 1, 0, 0]), np.array([0.0, 0, 0, 1]),
               np.array([0.0, 0.6, 0, 0.8]), np.array([1e-9, 0.6, 0.8, 0])]
        return [(q / np.linalg.norm(q), rng.uniform(-2000, 2000, 3)) for q in qs]

    def test_round_trips(self):
        for q, t in self.rotations():
            R = rot_from_q(q)
            T = homog(R, t)
            d = mdq.DQ.from_matrix(T)
            np.testing.assert_allclose(d.matrix(), T, rtol=0, atol=1e-9)
            Rd, td = d.rt()
            np.testing.assert_allclose(Rd, R, rtol=0, atol=1e-12)
            np.testing.assert_allclose(td, t, rtol=0, atol=1e-9)
            # w-first q, the same rotation (either sign)
            self.assertGreater(abs(np.dot(d.q, q)), 1 - 1e-12)
            d2 = mdq.DQ.from_rt(R, t)
            self.assertTrue(d2.isclose(d, rtol=0, atol=1e-12))
            d3 = mdq.DQ.from_qt(q, t)
            self.assertTrue(d3.isclose(d, rtol=0, atol=1e-9))
            # ROS order: x y z qx qy qz qw, scalar LAST
            ros = d.ros()
            np.testing.assert_allclose(ros[:3], t, rtol=0, atol=1e-9)
            s = 1.0 if np.dot(ros[[6, 3, 4, 5]], q) > 0 else -1.0
            np.testing.assert_allclose(s * ros[3:], [q[1], q[2], q[3], q[0]], rtol=0,
                                       atol=1e-12)
            back = mdq.DQ.from_ros(d.ros_string())
            np.testing.assert_allclose(back.matrix(), T, rtol=0, atol=1e-9)
            self.assertTrue(mdq.DQ(d.dq).isclose(d))

    def test_product_and_inverse(self):
        rot = self.rotations()
        for (qa, ta), (qb, tb) in zip(rot[::2], rot[1::2]):
            A, B = homog(rot_from_q(qa), ta), homog(rot_from_q(qb), tb)
            a, b = mdq.DQ.from_matrix(A), mdq.DQ.from_matrix(B)
            np.testing.assert_allclose((a * b).matrix(), A @ B, rtol=0, atol=1e-8)
            np.testing.assert_allclose(a.inv().matrix(), np.linalg.inv(A), rtol=0, atol=1e-8)
            np.testing.assert_allclose(a.conj().matrix(), np.linalg.inv(A), rtol=0, atol=1e-8)
            np.testing.assert_allclose((a * a.inv()).matrix(), np.eye(4), rtol=0, atol=1e-9)
            self.assertGreaterEqual(a.canonical().dq[0], 0.0)
            np.testing.assert_allclose(a.scaled(1e-3).t, ta * 1e-3, rtol=1e-12, atol=1e-15)
            self.assertAlmostEqual(a.angle, angle_between(np.eye(3), A[:3, :3]), places=9)


class TestBadInput(unittest.TestCase):
    """Bad input: an mdq.Error (one line) or a status, never a crash."""

    def good(self, n=6):
        rng = np.random.default_rng(3)
        X, Y = random_pose(rng), random_pose(rng)
        E = np.array([random_pose(rng) for _ in range(n)])
        C = np.array([np.linalg.inv(X) @ e @ Y for e in E])
        return E, C

    def refused(self, exc, *args, **kw):
        with self.assertRaises(exc) as cm:
            mdq.calibrate(*args, **kw)
        msg = str(cm.exception)
        self.assertTrue(msg)
        self.assertNotIn("\n", msg)
        return cm.exception

    def test_shapes(self):
        E, C = self.good()
        self.assertIn("(N,4,4)", str(self.refused(mdq.Error, E[:, :3, :3], C)))
        self.assertIn("one pose", str(self.refused(mdq.Error, E[0], C[0])))
        self.assertIn("5 poses, T_cam_target 6", str(self.refused(mdq.Error, E[:5], C)))
        self.refused(mdq.Error, "not poses", C)
        self.refused(mdq.Error, 42, C)
        self.refused(mdq.Error, [[1, 2, 3]] * 6, C)
        self.refused(mdq.Error, E, C, lines=[1, 2])
        self.refused(mdq.Error, E, C, lines=["a"] * 6)
        self.refused(mdq.Error, E, [(np.eye(3), [0, 0])] * 6)
        self.refused(mdq.Error, E, [(np.eye(2), [0, 0, 0])] * 6)
        self.refused(mdq.Error, E, [([2, 0, 0, 0], [0, 0, 0])] * 6)   # |q| = 2

    def test_values(self):
        E, C = self.good()
        bad = E.copy()
        bad[2, 0, 0] = np.nan
        e = self.refused(mdq.Error, bad, C)
        self.assertIn("T_robot_ee[2]", str(e))
        self.assertIn("NaN", str(e))
        bad = C.copy()
        bad[1, :3, :3] *= 2.0
        self.assertIn("T_cam_target[1]", str(self.refused(mdq.Error, E, bad)))
        bad = C.copy()
        bad[4, 3, :] = [0, 0, 1, 1]
        self.refused(mdq.Error, E, bad)
        self.refused(mdq.Error, np.zeros((6, 8)), C)
        with self.assertRaises(mdq.Error):
            mdq.DQ([0] * 8)
        with self.assertRaises(mdq.Error):
            mdq.DQ.from_ros("1 2 three")
        with self.assertRaises(mdq.Error):
            mdq.DQ.from_ros([1, 2, 3])

    def test_options(self):
        E, C = self.good()
        self.assertIn("eye-to-hand", str(self.refused(mdq.Error, E, C, setup="eye_to_hand")))
        self.refused(mdq.Error, E, C, method="opencv")
        self.refused(mdq.Error, E, C, units="inch")
        self.refused(mdq.Error, E, C, cam_units="cm")
        self.refused(mdq.Error, E, C, outliers="maybe")
        self.refused(mdq.Error, E, C, outlier_threshold=0.5)
        self.refused(mdq.Error, E, C, outlier_threshold=float("nan"))
        self.refused(mdq.Error, E, C, iterations=-1)
        self.refused(mdq.Error, E, C, iterations=1.5)
        self.refused(mdq.Error, E, C, setup=None)

    def test_no_transform(self):
        E, C = self.good()
        e = self.refused(mdq.CalibrationError, E[:2], C[:2])
        self.assertEqual(e.status, "too-few")
        self.assertIn("at least 3", str(e))
        self.assertIsNone(e.result["dual_quaternion"])
        self.assertEqual(self.refused(mdq.CalibrationError, [], []).status, "too-few")
        # no rotation at all: nothing makes X observable
        t = np.random.default_rng(5).uniform(-300, 300, (6, 3))
        E0 = np.array([homog(np.eye(3), ti) for ti in t])
        e = self.refused(mdq.CalibrationError, E0, E0)
        self.assertEqual(e.status, "degenerate")
        self.assertIn("never rotates", str(e))

    def test_random_garbage(self):
        # any scale (1e-300..1e300 mm), Inf/NaN, 0..11 poses, both setups and methods: an
        # mdq.Error / CalibrationError or a judged result, and the process survives
        rng = np.random.default_rng(11)
        seen = set()
        for _ in range(150):
            n = int(rng.integers(0, 12))
            scale = 10.0 ** rng.integers(-300, 300)
            E = np.array([random_pose(rng, scale) for _ in range(n)]).reshape(n, 4, 4)
            C = np.array([random_pose(rng, scale) for _ in range(n)]).reshape(n, 4, 4)
            if n and rng.random() < 0.3:
                C[rng.integers(n)][0, 3] = rng.choice([np.inf, -np.inf, np.nan, 1e308])
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    r = mdq.calibrate(E, C, method=str(rng.choice(["refined", "mdq"])),
                                      setup=str(rng.choice(["eye-to-hand", "eye-in-hand"])))
                self.assertIn(r.status, ("ok", "weak", "ambiguous", "inconsistent"))
                seen.add(r.status)
            except mdq.CalibrationError as e:
                self.assertIn(e.status, ("too-few", "degenerate", "failed"))
                seen.add(e.status)
            except mdq.Error as e:
                self.assertNotIn("\n", str(e))
                seen.add("error")
        self.assertTrue({"too-few", "error", "inconsistent"} <= seen, seen)

    def test_library_missing(self):
        env = dict(os.environ, MDQ_LIBRARY="/nonexistent/libmdqpy.so")
        p = subprocess.run([sys.executable, "-c", "import mdq"], env=env, capture_output=True,
                           text=True)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn("ImportError: mdq: libmdqpy.so not found", p.stderr)

    def test_numpy_missing(self):
        # a python3 without numpy (a virtualenv, pyenv): one sentence that says what to install
        code = "import sys; sys.modules['numpy'] = None; import mdq"
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        self.assertNotEqual(p.returncode, 0)
        last = p.stderr.strip().split("\n")[-1]
        self.assertTrue(last.startswith("ModuleNotFoundError: mdq needs numpy"), last)
        self.assertIn("apt-get install python3-numpy", last)
        self.assertIn("pip install numpy", last)


class TestInstall(unittest.TestCase):
    """cmake --install --component python: the package finds its library beside it."""

    def test_install_component(self):
        build, cmake = os.environ.get("MDQ_BUILD_DIR"), os.environ.get("MDQ_CMAKE")
        if not build or not cmake:
            self.skipTest("MDQ_BUILD_DIR / MDQ_CMAKE not set (run through ctest)")
        with tempfile.TemporaryDirectory() as prefix:
            p = subprocess.run([cmake, "--install", build, "--component", "python", "--prefix",
                                prefix], capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            pkg = os.path.join(prefix, "lib", "python3", "dist-packages")
            self.assertTrue(os.path.exists(os.path.join(pkg, "mdq", "libmdqpy.so")))
            env = {k: v for k, v in os.environ.items() if k not in ("MDQ_LIBRARY",
                                                                    "PYTHONPATH")}
            env["PYTHONPATH"] = pkg
            code = ("import mdq, numpy as np, sys; print(mdq.__file__); "
                    "print(mdq._lib.lib._name); "
                    "d = mdq.DQ.from_ros('1 2 3 0 0 0 1'); print(d.matrix()[0, 3])")
            p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                               text=True, cwd=prefix)
            self.assertEqual(p.returncode, 0, p.stderr)
            out = p.stdout.split("\n")
            self.assertTrue(out[0].startswith(pkg), out)
            self.assertEqual(out[1], os.path.join(pkg, "mdq", "libmdqpy.so"))
            self.assertEqual(float(out[2]), 1.0)


if __name__ == "__main__":
    unittest.main()
