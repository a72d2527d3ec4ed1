"""The gaitlift command line through its contracts (docs/formats.md): exit codes,
one-line errors naming file/line/field, and no partial output files."""
import csv
import json
import math
import unittest

from cli_support import MOCAP, CliTestCase, run

GOOD_BVH = (
    "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT LeftUpLeg\n  {\n    OFFSET 10 -5 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    JOINT LeftLeg\n    {\n      OFFSET 0 -42 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "      JOINT LeftFoot\n      {\n        OFFSET 0 -40 0\n        CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "        End Site\n        {\n          OFFSET 0 -5 12\n        }\n      }\n    }\n  }\n"
    "  JOINT RightUpLeg\n  {\n    OFFSET -10 -5 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    JOINT RightLeg\n    {\n      OFFSET 0 -42 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "      JOINT RightFoot\n      {\n        OFFSET 0 -40 0\n        CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "        End Site\n        {\n          OFFSET 0 -5 12\n        }\n      }\n    }\n  }\n}\n"
    "MOTION\nFrames: 3\nFrame Time: 0.0333333333\n"
    "0 92 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
    "0 92 5 0 0 0 10 0 0 -10 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
    "0 92 10 0 0 0 20 0 0 -20 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
)


class Help(CliTestCase):
    def test_help_lists_commands_with_examples(self):
        rc, out, _ = run("--help")
        self.assertEqual(rc, 0)
        for word in ("synth", "eval", "Example"):
            self.assertIn(word, out)

    def test_no_command_is_usage_error(self):
        rc, _, err = run()
        self.assertEqual(rc, 2)
        self.assertIn("error:", err)

    def test_unknown_option_is_usage_error(self):
        rc, _, err = run("synth", "x.bvh", "-o", "y.csv", "--bogus")
        self.assertEqual(rc, 2)
        self.assertIn("--bogus", err)


class Synth(CliTestCase):
    def test_writes_tracks_truth_and_camera(self):
        out = self.dir / "t.csv"
        truth = self.dir / "j.csv"
        rc, stdout, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", out, "--truth", truth,
                              "--noise-px", "1", "--seed", "3")
        self.assertEqual(rc, 0, err)
        self.assertIn("centimetres", stdout)
        cam = self.dir / "t.camera.yaml"
        self.assertTrue(cam.exists())
        rows = list(csv.DictReader(out.open()))
        self.assertEqual(len(rows), 171)
        self.assertIn("LKnee_x", rows[0])
        jrows = list(csv.DictReader(truth.open()))
        self.assertEqual(len(jrows), 171)
        # Same seed, same bytes.
        out2 = self.dir / "t2.csv"
        rc, _, _ = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", out2, "--noise-px", "1", "--seed", "3",
                       "--camera-out", self.dir / "c2.yaml")
        self.assertEqual(rc, 0)
        self.assertEqual(out.read_bytes(), out2.read_bytes())

    def test_placed_camera_is_a_valid_camera_file(self):
        out = self.dir / "t.csv"
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_007_04.bvh", "-o", out, "--yaw", "60")
        self.assertEqual(rc, 0, err)
        # The written camera has extrinsics, so synth with it places nothing and gives the same tracks.
        out2 = self.dir / "t2.csv"
        rc, stdout, err = run("synth", MOCAP / "cmu_ccrig_007_04.bvh", "--camera", self.dir / "t.camera.yaml",
                              "-o", out2)
        self.assertEqual(rc, 0, err)
        self.assertNotIn("camera: level", stdout)
        self.assertEqual(out.read_bytes(), out2.read_bytes())

    def bvh_case(self, text, expect):
        bad = self.write("bad.bvh", text if isinstance(text, bytes) else text)
        out = self.dir / "out.csv"
        return self.assertBadInput(["synth", bad, "-o", out], ["bad.bvh"] + expect, [out])

    def test_bad_bvh_inputs(self):
        g = GOOD_BVH
        self.bvh_case(b"\xef\xbb\xbf" + g.encode(), ["line 1", "byte-order mark"])
        self.bvh_case(g.replace("Frames: 3", "Frames: 5"), ["says 5 but only 3"])
        self.bvh_case(g.replace("Frames: 3", "Frames: 2000000000"), ["limit"])
        self.bvh_case(g.replace("Frames: 3", "Frames: -1"), ["Frames:", ">= 1"])
        self.bvh_case(g.replace("0 92 10 0 0 0 20", "0 92 10 0 0 20"), ["line 50", "23 values, expected 24"])
        self.bvh_case(g.replace("0 92 10 0 0 0 20", "0 92 nan 0 0 0 20"), ["line 50", "not a finite number"])
        self.bvh_case(g.replace("Frame Time: 0.0333333333", "Frame Time: 0"), ["Frame Time", "> 0"])
        self.bvh_case(g.replace("Frame Time: 0.0333333333", "Frame Time: 0,033"), ["Frame Time", "'.' decimals"])
        self.bvh_case(g.replace("JOINT RightUpLeg", "JOINT LeftUpLeg"), ["used twice"])
        self.bvh_case(g.replace("JOINT LeftUpLeg", "JOINT Thing").replace("JOINT RightUpLeg", "JOINT Other"),
                      ["left leg", "thigh"])
        self.bvh_case("", ["HIERARCHY"])

    def test_existing_output_is_untouched_on_bad_input(self):
        out = self.write("out.csv", "precious\n")
        bad = self.write("bad.bvh", GOOD_BVH.replace("Frames: 3", "Frames: 9"))
        self.assertBadInput(["synth", bad, "-o", out], ["bad.bvh"], [out])

    def camera_case(self, text, expect, name="cam.yaml"):
        cam = self.write(name, text)
        out = self.dir / "out.csv"
        return self.assertBadInput(["synth", MOCAP / "cmu_ccrig_002_01.bvh", "--camera", cam, "-o", out],
                                   [name] + expect, [out])

    def test_bad_camera_inputs(self):
        k = "image_width: 640\nimage_height: 480\n"
        self.camera_case(k + "camera_matrix: [0,0,320,0,900,240,0,0,1]\n", ["fx and fy", "> 0"])
        self.camera_case(k + "camera_matrix: [nan,0,320,0,900,240,0,0,1]\n", ["camera_matrix"])
        self.camera_case(k + "camera_matrix: [900,0,320,0,900,240,0,0,1]\ndistortion_coefficients: [0,0,0]\n",
                         ["distortion_coefficients", "4, 5, 8, 12 or 14"])
        self.camera_case(k + "camera_matrix: [900,0,320,0,900,240,0,0,1]\nrotation_matrix: [1,0,0,0,1,0,0,0.5,1]\n"
                         "translation: [0,0,0]\n", ["rotation_matrix", "orthonormal"])
        self.camera_case("image_width: -4\nimage_height: 480\ncamera_matrix: [900,0,320,0,900,240,0,0,1]\n",
                         ["image_width"])
        self.camera_case(k, ["camera_matrix: missing"])
        self.camera_case('{"image_width": 640, "image_height": 480, "camera_matrix": [900,0,320,0,900,240,0,0,1]',
                         ["not valid OpenCV JSON"], name="cam.json")

    def test_missing_file_and_output_equal_to_input(self):
        out = self.dir / "out.csv"
        self.assertBadInput(["synth", self.dir / "nope.bvh", "-o", out], ["nope.bvh", "no such file"], [out])
        bvh = self.write("in.bvh", GOOD_BVH)
        self.assertBadInput(["synth", bvh, "-o", bvh], ["also an input"], [bvh])
        self.assertBadInput(["synth", bvh, "-o", self.dir / "no" / "x.csv"], ["does not exist"])

    def test_outputs_that_collide_are_refused_before_any_work(self):
        tracks = self.dir / "t.csv"
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", tracks)
        self.assertEqual(rc, 0, err[-400:])
        cam = self.dir / "t.camera.yaml"
        bvh, glb = self.dir / "a.bvh", self.dir / "a.glb"
        base = ["convert", tracks, "--camera", cam]
        self.assertBadInput(base + ["-o", bvh, "--joints-out", bvh], ["--joints-out", "is also an -o output"], [bvh])
        # The same file spelled two ways is still the same file.
        self.assertBadInput(base + ["-o", bvh, "-o", self.dir / "." / "a.bvh"], ["named twice"], [bvh])
        self.assertBadInput(base + ["-o", glb, "--joints-out", tracks], ["--joints-out", "also an input"], [glb])
        self.assertBadInput(base + ["-o", glb, "--camera-out", cam],
                            ["--camera-out"], [glb])

    def test_bad_options(self):
        out = self.dir / "out.csv"
        self.assertBadInput(["synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", out, "--noise-px", "-1"],
                            ["--noise-px"], [out])
        self.assertBadInput(["synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", out, "--dropout", "1.5"],
                            ["--dropout"], [out])
        self.assertBadInput(["synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", out, "--units", "furlong"],
                            ["--units"], [out])

    def test_bad_solver_priors(self):
        # A prior of 0 or less would divide by zero inside the solver: refused, naming the flag.
        good = self.write("t.csv", "frame,time,LHip_x,LHip_y,LKnee_x,LKnee_y,LAnkle_x,LAnkle_y\n" +
                          "".join(f"{f},{f / 30},{300 + f},200,{305 + f},260,{302 + f},320\n" for f in range(8)))
        out = self.dir / "j.csv"
        for flag, value in (("--prior-tilt-deg", "0"), ("--prior-hip-accel", "-3"), ("--robust-loss-px", "nan"),
                            ("--prior-stance-slip", "-0.1"), ("--prior-travel-deg", "-1"),
                            ("--prior-thigh-sum-deg", "-5"), ("--prior-foot-deg", "-1"),
                            ("--prior-stance-width-deg", "0"), ("--prior-floor-below-m", "-0.01"),
                            ("--prior-walk-stance-deg", "-1"), ("--prior-pelvis-accel", "0"),
                            ("--prior-stance-tilt-deg", "45"), ("--prior-pendulum", "0.2"),
                            ("--prior-pendulum", "nan")):
            self.assertBadInput(["reconstruct", good, "--camera", "paper", "-o", out, flag, value], [flag], [out])


class TracksInput(CliTestCase):
    """Bad tracks CSVs through reconstruct and convert: exit 2, one line, no output."""

    HEAD = "frame,time,LHip_x,LHip_y,LKnee_x,LKnee_y,LAnkle_x,LAnkle_y,RHip_x,RHip_y,RKnee_x,RKnee_y,RAnkle_x,RAnkle_y\n"
    RIGHT = ",310,200,315,260,312,320"  # The right leg's points, appended to a row written out by hand.

    def rows(self, n=6, **edit):
        out = []
        for f in range(n):
            out.append(f"{f},{f / 30},{300 + f},{200},{305 + f},{260},{302 + f},{320},{310 + f},{200},{315 + f},{260},"
                       f"{312 + f},{320}")
        return out

    def case(self, text, expect):
        bad = self.write("bad.csv", text)
        for cmd in (["reconstruct", bad, "--camera", "paper", "-o", self.dir / "j.csv"],
                    ["convert", bad, "--camera", "paper", "-o", self.dir / "w.bvh", "-o", self.dir / "w.glb"]):
            self.assertBadInput(cmd, ["bad.csv"] + expect, [self.dir / "j.csv", self.dir / "w.bvh", self.dir / "w.glb"])

    def test_bad_tracks(self):
        r = self.rows()
        self.case(self.HEAD + "\n".join(r[:2] + ["2,0.0666,inf,200,307,260,304,320" + self.RIGHT] + r[3:]) + "\n", ["line 4", "not finite"])
        self.case(self.HEAD + "\n".join(r[:2] + ["2,0.0666,abc,200,307,260,304,320" + self.RIGHT] + r[3:]) + "\n", ["line 4", "LHip_x", "not a number"])
        self.case(self.HEAD + "\n".join(r[:3] + [r[1]] + r[4:]) + "\n", ["line 5", "frame 1 does not follow frame 2"])
        self.case(self.HEAD + "\n".join(r[:2] + ["2,0.0333,302,200,307,260,304,320" + self.RIGHT] + r[3:]) + "\n", ["time", "does not increase"])
        self.case(self.HEAD + "\n".join(r[:2] + ["2,0.0666,302,200,307"] + r[3:]) + "\n", ["line 4", "expected 14"])
        self.case(self.HEAD.replace("LKnee_x", "LHip_x") + "\n".join(r) + "\n", ["appears twice"])
        self.case(self.HEAD + "\n".join(r[:2] + ["2,0,066,302,200,307,260,304,320" + self.RIGHT] + r[3:]) + "\n", ["comma decimal"])
        self.case("frame,time,LHip_x,LHip_y\n" + "\n".join(f"{f},{f / 30},1,2" for f in range(6)) + "\n", ["hip, knee and ankle"])
        self.case(self.HEAD + "\n".join(r[:3]) + "\n", ["at least 4"])
        # One leg tracked: refused before the solve, naming the points that are missing.
        one_leg = "frame,time,LHip_x,LHip_y,LKnee_x,LKnee_y,LAnkle_x,LAnkle_y\n" + "".join(
            f"{f},{f / 30},{300 + f},200,{305 + f},260,{302 + f},320\n" for f in range(8))
        self.case(one_leg, ["no RHip RKnee RAnkle points", "both legs"])
        # Both legs' columns, the ankles never in view (below the frame's edge): said so, not "track both legs".
        no_ankles = "frame,time,LHip_x,LHip_y,LKnee_x,LKnee_y,LAnkle_x,LAnkle_y,RHip_x,RHip_y,RKnee_x,RKnee_y," \
                    "RAnkle_x,RAnkle_y\n" + "".join(f"{f},{f / 30},{300 + f},200,{305 + f},260,,,{300 + f},204,"
                                                     f"{298 + f},262,,\n" for f in range(8))
        self.case(no_ankles, ["LAnkle RAnkle: no point in any frame", "out of the image"])
        self.case("", ["empty"])

    def test_missing_points_are_not_errors_and_bom_crlf_are_accepted(self):
        r = self.rows(40)
        text = "\ufeff" + self.HEAD.replace("\n", "\r\n") + "\r\n".join(r[:5] + ["5,0.1666,,,nan,nan,310,320" + self.RIGHT] + r[6:]) + "\r\n"
        good = self.write("good.csv", text)
        rc, out, err = run("reconstruct", good, "--camera", "paper", "-o", self.dir / "j.csv", "--thigh", "0.4", "--shank", "0.4")
        self.assertEqual(rc, 0, err)
        rows = list(csv.DictReader((self.dir / "j.csv").open()))
        self.assertIn("LHip", rows[5]["filled"])
        self.assertIn("LKnee", rows[5]["filled"])


class Eval(CliTestCase):
    def make_truth(self):
        truth = self.dir / "truth.csv"
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", self.dir / "t.csv", "--truth", truth)
        self.assertEqual(rc, 0, err)
        return truth

    def test_self_is_zero_and_offset_is_measured(self):
        truth = self.make_truth()
        rc, out, err = run("eval", truth, truth, "--json")
        self.assertEqual(rc, 0, err)
        r = json.loads(out)
        self.assertAlmostEqual(r["overall"]["mpjpe_mm"], 0.0, places=9)
        self.assertEqual(r["frames"]["common"], 171)
        # Shift every x by 3 cm and y by 4 cm: MPJPE 50 mm, root-relative and PA 0.
        rows = list(csv.DictReader(truth.open()))
        shifted = self.dir / "est.csv"
        with shifted.open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=rows[0].keys())
            w.writeheader()
            for row in rows:
                for k in row:
                    if k.endswith("_x"):
                        row[k] = repr(float(row[k]) + 0.03)
                    elif k.endswith("_y"):
                        row[k] = repr(float(row[k]) + 0.04)
                w.writerow(row)
        rc, out, err = run("eval", truth, shifted, "--json")
        self.assertEqual(rc, 0, err)
        r = json.loads(out)
        self.assertAlmostEqual(r["overall"]["mpjpe_mm"], 50.0, places=6)
        self.assertAlmostEqual(r["overall"]["root_relative_mpjpe_mm"], 0.0, places=6)
        self.assertLess(r["overall"]["pa_mpjpe_mm"], 1e-6)
        self.assertIn("LKnee", r["per_joint"])
        rc, out, _ = run("eval", truth, shifted)
        self.assertEqual(rc, 0)
        self.assertIn("overall", out)

    def test_bad_joints_files(self):
        truth = self.make_truth()
        bad = self.write("bad.csv", "frame,LHip_x,LHip_y,LHip_z\n0,1,2,abc\n")
        self.assertBadInput(["eval", truth, bad], ["bad.csv", "line 2", "LHip_z", "not a number"])
        bad = self.write("bad.csv", "frame,LHip_x,LHip_y,LHip_z\n0,1,2,3\n0,1,2,3\n")
        self.assertBadInput(["eval", truth, bad], ["bad.csv", "line 3", "does not follow"])
        bad = self.write("bad.csv", "frame,LHip_x,LHip_y,LHip_z\n500,1,2,3\n")
        self.assertBadInput(["eval", truth, bad], ["share no frame"])


if __name__ == "__main__":
    unittest.main()
