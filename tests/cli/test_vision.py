"""The camera-image commands end to end: render-board -> calibrate, synth
--video -> track -> convert (BVH), preview; and their bad inputs."""
import csv
import json
import math
import pathlib
import re
import shutil
import subprocess

import struct
import xml.etree.ElementTree as ET

from cli_support import BIN, MOCAP, SHARED, CliTestCase, run

CAMERA = """%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 610., 0., 327.5, 0., 605., 236., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.22, 0.08, 0.0012, -0.0008, -0.01 ]
"""


def matrix(text, name):
    m = re.search(name + r":.*?data: \[([^\]]*)\]", text, re.S)
    return [float(v) for v in m.group(1).replace("\n", " ").split(",")]


class Vision(CliTestCase):
    def test_calibrate_recovers_the_rendered_camera(self):
        cam = self.write("true.yaml", CAMERA)
        rc, out, err = run("render-board", "--camera", cam, "-o", self.dir / "views", "--board", "9x6", "--square",
                           "0.03", "--views", "25", "-q")
        self.assertEqual(rc, 0, err)
        views = sorted((self.dir / "views").glob("view_*.png"))
        self.assertEqual(len(views), 25)
        rc, out, err = run("calibrate", *views, "--board", "9x6", "--square", "0.03", "-o", self.dir / "cal.yaml")
        self.assertEqual(rc, 0, err)
        self.assertIn("25 views", out)
        k = matrix((self.dir / "cal.yaml").read_text(), "camera_matrix")
        for got, want in ((k[0], 610), (k[4], 605), (k[2], 327.5), (k[5], 236)):
            self.assertLess(abs(got - want) / want, 0.005, (got, want))
        # What calibrate writes is a camera file the solver reads.
        rc, out, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "--camera", self.dir / "cal.yaml", "-o",
                           self.dir / "t.csv", "-q")
        self.assertEqual(rc, 0, err)

    def test_calibrate_bad_inputs(self):
        blank = self.write("blank.png", b"\x89PNG\r\n\x1a\n not really", "wb")
        out = self.dir / "cal.yaml"
        self.assertBadInput(["calibrate", blank, "-o", out], "blank.png", [out])
        self.assertBadInput(["calibrate", self.dir / "none.png", "-o", out], "none.png", [out])
        self.assertBadInput(["calibrate", blank, "--board", "9by6", "-o", out], "--board", [out])
        self.assertBadInput(["calibrate", blank, "--charuco", "-o", out], "--marker", [out])

    def test_track_a_rendered_walk_and_convert_it_to_bvh(self):
        d = self.dir
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "--camera", "paper", "-o", d / "t.csv",
                         "--truth", d / "truth.csv", "--video", d / "walk.avi", "-q")
        self.assertEqual(rc, 0, err)
        self.assertEqual((d / "walk.avi").read_bytes()[:4], b"RIFF")
        rc, out, err = run("track", d / "walk.avi", "-o", d / "tracked.csv")
        self.assertEqual(rc, 0, err)
        truth = {r["frame"]: r for r in csv.DictReader(open(d / "t.csv"))}
        se, n = 0.0, 0
        for r in csv.DictReader(open(d / "tracked.csv")):
            t = truth[r["frame"]]
            for j in ("LHip", "LKnee", "LAnkle", "RHip", "RKnee", "RAnkle"):
                if r[j + "_x"] and t[j + "_x"]:
                    se += (float(r[j + "_x"]) - float(t[j + "_x"])) ** 2 + (float(r[j + "_y"]) - float(t[j + "_y"])) ** 2
                    n += 1
        self.assertGreater(n, 850)  # 171 frames, six joints, the walker partly out of the image
        self.assertLess(math.sqrt(se / n), 1.0)
        rc, out, err = run("convert", d / "tracked.csv", "--camera", d / "t.camera.yaml", "-o", d / "walk.bvh",
                           "--joints-out", d / "est.csv", "--thigh", "0.477", "--shank", "0.498", "-q")
        self.assertEqual(rc, 0, err)
        # The walker enters and leaves the image: the frames at either end with less than four of the six leg
        # points tracked are left out (extrapolated, they came out 0.2-0.9 m wrong), the rest solved.
        rows = list(csv.DictReader(open(d / "tracked.csv")))
        legs = ("LHip", "LKnee", "LAnkle", "RHip", "RKnee", "RAnkle")
        mostly = [k for k, r in enumerate(rows) if sum(1 for j in legs if r[j + "_x"]) >= 4]
        self.assertGreater(mostly[-1] - mostly[0] + 1, 140)
        bvh = (d / "walk.bvh").read_text()
        self.assertIn(f"Frames: {mostly[-1] - mostly[0] + 1}\n", bvh)
        rc, out, err = run("eval", d / "truth.csv", d / "est.csv", "--json")
        self.assertEqual(rc, 0, err)
        import json
        self.assertLess(json.loads(out)["overall"]["root_relative_mpjpe_mm"], 60)

        rc, out, err = run("preview", d / "est.csv", "--camera", d / "t.camera.yaml", "--tracks", d / "tracked.csv",
                           "--video", d / "walk.avi", "-o", d / "prev")
        self.assertEqual(rc, 0, err)
        for name in ("contact_sheet.png", "angles.png", "trajectories.png"):
            self.assertEqual((d / "prev" / name).read_bytes()[:8], b"\x89PNG\r\n\x1a\n", name)
        self.assertEqual((d / "prev" / "preview.avi").read_bytes()[:4], b"RIFF")
        self.assertEqual(sorted(p.name for p in (d / "prev").iterdir()),
                         ["angles.png", "contact_sheet.png", "preview.avi", "trajectories.png"])

    def test_preview_over_a_real_video(self):
        # pose2sim's cam01: its OpenPose JSON, its video, and its Qualisys
        # calibration (intrinsics in 1/64 px) turned into an OpenCV camera.
        pose = SHARED / "keypoints_2d" / "openpose_body25b_pose2sim_cam01"
        cam = ET.parse(pose / "Calib.qca.txt").getroot().find("cameras")[0].find("intrinsic").attrib
        v = {k: float(x) for k, x in cam.items()}
        yaml = CAMERA.replace("640", "1088").replace("480", "1920").replace(
            "610., 0., 327.5, 0., 605., 236.",
            f"{v['focalLengthU'] / 64!r}, 0., {v['centerPointU'] / 64!r}, 0., {v['focalLengthV'] / 64!r}, "
            f"{v['centerPointV'] / 64!r}").replace(
            "-0.22, 0.08, 0.0012, -0.0008, -0.01",
            f"{v['radialDistortion1']!r}, {v['radialDistortion2']!r}, {v['tangentalDistortion1']!r}, "
            f"{v['tangentalDistortion2']!r}, {v['radialDistortion3']!r}")
        camfile = self.write("cam01.yaml", yaml)
        rc, out, err = run("import", pose, "-o", self.dir / "t.csv", "--fps", "60", "-q")
        self.assertEqual(rc, 0, err)
        # The person balances and takes one stride in these 1.65 s; whether the gate takes the fit for a walk
        # depends on the priors (docs/benchmarks.md, "The floor held closer"), so --force writes it either way.
        rc, out, err = run("reconstruct", self.dir / "t.csv", "--camera", camfile, "-o", self.dir / "j.csv",
                           "--height", "1.75", "--force")
        self.assertEqual(rc, 0, err)
        rms = float(re.search(r"RMS reprojection ([0-9.]+) px", out).group(1))
        self.assertLess(rms, 5.0)  # The legs re-project onto the person.
        rc, out, err = run("preview", self.dir / "j.csv", "--camera", camfile, "--tracks", self.dir / "t.csv",
                           "--video", SHARED / "video" / "pose2sim_balancing_cam01.mp4", "-o", self.dir / "prev")
        self.assertEqual(rc, 0, err)
        png = (self.dir / "prev" / "contact_sheet.png").read_bytes()
        self.assertEqual(png[:8], b"\x89PNG\r\n\x1a\n")
        self.assertEqual(struct.unpack(">II", png[16:24]), (4 * 544, 3 * 960))  # 4x3 half-size frames.
        self.assertGreater(len(png), 1_000_000)  # Video frames, not a blank canvas.
        # Without extrinsics and without tracks the camera height is unknown: said plainly.
        self.assertBadInput(["preview", self.dir / "j.csv", "--camera", camfile, "-o", self.dir / "p2"], "--tracks")

    def test_track_and_preview_bad_inputs(self):
        notvideo = self.write("walk.avi", "this is not a video\n")
        out = self.dir / "t.csv"
        self.assertBadInput(["track", notvideo, "-o", out], "walk.avi", [out])
        self.assertBadInput(["track", self.dir / "missing.avi", "-o", out], "missing.avi", [out])
        self.assertBadInput(["track", notvideo, "-o", out, "--hues", "0,30,60,90,120,999"], "--hues", [out])
        joints = self.write("j.csv", "frame,time,LHip_x\n")
        self.assertBadInput(["preview", joints, "--camera", "paper", "-o", self.dir / "p"], "j.csv")


class PluginCase(CliTestCase):
    """The binary under test, what it links, and a copy of it alone in a folder (no plugin beside it)."""

    def binary(self):
        return pathlib.Path(shutil.which(BIN) or BIN).resolve()

    def linked_libraries(self):
        return subprocess.run(["ldd", self.binary()], capture_output=True, text=True, check=True).stdout

    def lone_binary(self):
        lone = self.dir / "bin" / "gaitlift"
        lone.parent.mkdir()
        shutil.copy(self.binary(), lone)
        return lone


class VisionPlugin(PluginCase):
    """OpenCV's image and video libraries are loaded only by the commands that
    read or write images (they cost every other command ~0.2 s of start)."""

    def test_the_binary_does_not_link_opencv_video_or_image_io(self):
        libs = self.linked_libraries()
        self.assertNotIn("libopencv_videoio", libs)
        self.assertNotIn("libopencv_imgcodecs", libs)
        self.assertLess(len(libs.splitlines()), 80, libs)

    def test_a_binary_without_its_plugin_says_what_is_missing(self):
        lone = self.lone_binary()
        p = subprocess.run([lone, "track", self.dir / "none.avi", "-o", self.dir / "t.csv"], capture_output=True,
                           text=True)
        self.assertEqual(p.returncode, 3, p.stderr)
        self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
        self.assertIn("libgaitlift_vision.so", p.stderr)
        self.assertIn(str(lone.parent), p.stderr)
        self.assertFalse((self.dir / "t.csv").exists())
        # Everything that does not touch images works without it.
        p = subprocess.run([lone, "synth", MOCAP / "cmu_ccrig_002_01.bvh", "--camera", "paper", "-o",
                            self.dir / "t.csv", "-q"], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        p = subprocess.run([lone, "synth", MOCAP / "cmu_ccrig_002_01.bvh", "--camera", "paper", "-o",
                            self.dir / "t2.csv", "--video", self.dir / "w.avi", "-q"], capture_output=True, text=True)
        self.assertEqual(p.returncode, 3, p.stderr)
        self.assertFalse((self.dir / "t2.csv").exists())


class SkeletonPlugin(PluginCase):
    """assimp (skeleton files) is loaded only by a command given one: it cost
    every other command ~2 ms of a ~10 ms start."""

    def test_the_binary_does_not_link_assimp_and_reads_a_rig_through_the_plugin(self):
        libs = self.linked_libraries()
        self.assertNotIn("libassimp", libs)
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "--camera", "paper", "-o", self.dir / "t.csv",
                         "--truth", self.dir / "j.csv", "-q")
        self.assertEqual(rc, 0, err)
        rc, _, err = run("retarget", self.dir / "j.csv", "-o", self.dir / "rig.bvh", "--skeleton",
                         MOCAP / "cmu_cgspeedmax_131_01.bvh", "-q")
        self.assertEqual(rc, 0, err)
        self.assertTrue((self.dir / "rig.bvh").read_text().startswith("HIERARCHY"))
        # Without the plugin beside it: one line naming it, exit 3, nothing written.
        lone = self.lone_binary()
        p = subprocess.run([lone, "retarget", self.dir / "j.csv", "-o", self.dir / "lone.bvh", "--skeleton",
                            MOCAP / "cmu_cgspeedmax_131_01.bvh", "-q"], capture_output=True, text=True)
        self.assertEqual(p.returncode, 3, p.stderr)
        self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
        self.assertIn("libgaitlift_skeleton.so", p.stderr)
        self.assertFalse((self.dir / "lone.bvh").exists())
        p = subprocess.run([lone, "retarget", self.dir / "j.csv", "-o", self.dir / "cmu.bvh", "--skeleton", "cmu", "-q"],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)


class CeresPlugin(PluginCase):
    """Ceres Solver's minimiser (--minimiser ceres, the reference) is loaded only
    by a solve that asks for it: its sparse linear algebra (CHOLMOD, LAPACK,
    BLAS) cost every command a dozen shared libraries at start."""

    def test_the_binary_does_not_link_cholmod_and_solves_with_ceres_through_the_plugin(self):
        libs = self.linked_libraries()
        self.assertNotIn("libcholmod", libs)
        self.assertNotIn("libcxsparse", libs)
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "--camera", "paper", "-o", self.dir / "t.csv",
                         "--truth", self.dir / "j.csv", "--noise-px", "1", "-q")
        self.assertEqual(rc, 0, err)
        solve = ["reconstruct", self.dir / "t.csv", "--camera", self.dir / "t.camera.yaml", "--thigh", "0.45",
                 "--shank", "0.44", "-q"]
        for m in ("own", "ceres"):
            rc, _, err = run(*solve, "-o", self.dir / f"{m}.csv", "--minimiser", m)
            self.assertEqual(rc, 0, err)
        # The same optimum (tests/unit RobustSolver.OwnMinimiserStopsAtCeresOptimum: within a few mm).
        rc, out, err = run("eval", self.dir / "own.csv", self.dir / "ceres.csv", "--json")
        self.assertEqual(rc, 0, err)
        self.assertLess(json.loads(out)["overall"]["mpjpe_mm"], 5.0)
        # Without the plugin beside it: one line naming it, exit 3, nothing written; the own minimiser needs none.
        lone = self.lone_binary()
        p = subprocess.run([lone, *solve, "-o", self.dir / "lone.csv", "--minimiser", "ceres"], capture_output=True,
                           text=True)
        self.assertEqual(p.returncode, 3, p.stderr)
        self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
        self.assertIn("libgaitlift_ceres.so", p.stderr)
        self.assertFalse((self.dir / "lone.csv").exists())
        p = subprocess.run([lone, *solve, "-o", self.dir / "lone.csv"], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
