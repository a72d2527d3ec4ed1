"""Cameras users have (#22): Pose2Sim / Sports2D Calib.toml and Qualisys
.qca.txt read (their Z-up world turned Y-up), the camera of a file that holds
several picked by --camera-name, and sizes that do not match refused."""
import csv
import math
import re

from cli_support import MOCAP, SHARED, CliTestCase, run


def rodrigues(R):
    """The rotation vector of a 3x3 rotation (rows), by hand (no numpy here)."""
    c = max(-1.0, min(1.0, (R[0][0] + R[1][1] + R[2][2] - 1) / 2))
    angle = math.acos(c)
    if angle < 1e-12:
        return [0.0, 0.0, 0.0]
    axis = [R[2][1] - R[1][2], R[0][2] - R[2][0], R[1][0] - R[0][1]]
    n = math.sqrt(sum(a * a for a in axis))
    return [a / n * angle for a in axis]


def yaml_matrix(text, name):
    m = re.search(name + r":.*?data:\s*\[([^\]]*)\]", text, re.S)
    return [float(x) for x in m.group(1).split(",")]


class Cameras(CliTestCase):
    def test_a_pose2sim_toml_gives_the_joints_of_the_equivalent_opencv_yaml(self):
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", self.dir / "t.csv", "--noise-px", "1",
                         "--cam-height", "1.6", "--pitch", "8", "--yaw", "70", "-q")
        self.assertEqual(rc, 0, err)
        yaml = (self.dir / "t.camera.yaml").read_text()
        K = yaml_matrix(yaml, "camera_matrix")
        R = yaml_matrix(yaml, "rotation_matrix")
        t = yaml_matrix(yaml, "translation")
        Ry = [R[0:3], R[3:6], R[6:9]]
        # The same camera in Pose2Sim's Z-up world: p_yup = A p_zup, so R_zup = R_yup A.
        A = [[1, 0, 0], [0, 0, 1], [0, -1, 0]]
        Rz = [[sum(Ry[i][k] * A[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
        toml = (f"[cam_01]\nname = \"cam_01\"\nsize = [ 640.0, 480.0,]\n"
                f"matrix = [ [ {K[0]!r}, 0.0, {K[2]!r},], [ 0.0, {K[4]!r}, {K[5]!r},], [ 0.0, 0.0, 1.0,],]\n"
                f"distortions = [ 0.0, 0.0, 0.0, 0.0,]\nrotation = [ {', '.join(repr(v) for v in rodrigues(Rz))},]\n"
                f"translation = [ {', '.join(repr(v) for v in t)},]\nfisheye = false\n\n"
                "[metadata]\nadjusted = false\nerror = 0.0\n")
        (self.dir / "Calib.toml").write_text(toml)
        for cam, out in (("t.camera.yaml", "a.csv"), ("Calib.toml", "b.csv")):
            rc, stdout, err = run("reconstruct", self.dir / "t.csv", "--camera", self.dir / cam, "-o", self.dir / out,
                                  "--thigh", "0.45", "--shank", "0.46")
            self.assertEqual(rc, 0, err)
        self.assertIn("camera 'cam_01' of", stdout)
        with open(self.dir / "a.csv") as fa, open(self.dir / "b.csv") as fb:
            a, b = list(csv.DictReader(fa)), list(csv.DictReader(fb))
        self.assertEqual(len(a), len(b))
        worst = max(abs(float(ra[k]) - float(rb[k])) for ra, rb in zip(a, b) for k in ra
                    if k.endswith(("_x", "_y", "_z")) and ra[k])
        self.assertLess(worst, 5e-5)  # Metres: the two files' numbers agree to rounding, and the solve's path may part there.

    def test_the_shared_sports2d_and_pose2sim_calibrations_are_read(self):
        toml = SHARED / "video" / "sports2d_Calib_demo.toml"
        rc, out, err = run("reconstruct", SHARED / "keypoints_2d" / "mediapipe_sports2d_walk", "--camera", toml, "-o",
                           self.dir / "j.csv", "--height", "1.65")
        self.assertEqual(rc, 0, err)
        self.assertIn("camera 'demo' of", out)
        self.assertIn("world from camera extrinsics", out)
        qca = SHARED / "keypoints_2d" / "openpose_body25b_pose2sim_cam01" / "Calib.qca.txt"
        rc, _, err = run("import", SHARED / "keypoints_2d" / "openpose_body25b_pose2sim_cam01", "-o",
                         self.dir / "op.csv", "--fps", "60", "-q")
        self.assertEqual(rc, 0, err)
        # The clip is someone balancing, not walking: the gate refuses it (exit 4); the camera is what is tested here.
        rc, out, err = run("reconstruct", self.dir / "op.csv", "--camera", qca, "-o", self.dir / "j2.csv",
                           "--height", "1.75", "--force")
        self.assertEqual(rc, 0, err)
        self.assertIn("the thighs do not swing in turn", err)
        self.assertIn("camera 'cam_01' of", out)
        self.assertIn("4 cameras", out)
        # Another camera of the file by name; an unknown name lists them.
        rc, out, err = run("reconstruct", self.dir / "op.csv", "--camera", qca, "--camera-name", "cam_02", "-o",
                           self.dir / "j3.csv", "--height", "1.75", "--force")
        self.assertIn("camera 'cam_02' of", out)
        self.assertBadInput(["reconstruct", self.dir / "op.csv", "--camera", qca, "--camera-name", "cam_9", "-o",
                             self.dir / "j4.csv", "--height", "1.75"], ["cam_9", "cam_01, cam_02, cam_03, cam_04"])
        # The Qualisys camera's image, from its field of view.
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "--camera", qca, "-o", self.dir / "s.csv", "-q")
        self.assertIn(rc, (0, 3))  # Whatever the synth: the camera file read (exit 2 would be a reading error).

    def test_an_unreadable_camera_file_says_which_forms_are_accepted(self):
        bad = self.write("cam.txt", "this is not a camera\n")
        self.assertBadInput(["reconstruct", self.write("t.csv", "frame,LHip_x,LHip_y\n0,1,2\n"), "--camera", bad, "-o",
                             self.dir / "j.csv"], ["Calib.toml", "qca.txt", "OpenCV YAML"])
        toml = self.write("Calib.toml", "[cam_01]\nmatrix = [[1000.0, 0.0, 320.0], [0.0, 1000.0, 240.0], [0, 0, 1]]\n")
        self.assertBadInput(["reconstruct", self.dir / "t.csv", "--camera", toml, "-o", self.dir / "j.csv"],
                            ["[cam_01]", "size"])

    def test_tracks_for_another_cameras_image_are_refused_and_small_differences_warned(self):
        # OpenPose on a 1088x1920 video, with a 640x480 camera.
        rc, _, err = run("import", SHARED / "keypoints_2d" / "openpose_body25b_pose2sim_cam01", "-o",
                         self.dir / "op.csv", "--fps", "60", "-q")
        self.assertEqual(rc, 0, err)
        line = self.assertBadInput(["reconstruct", self.dir / "op.csv", "--camera", "paper", "-o", self.dir / "j.csv",
                                    "--height", "1.75"], ["640x480", "another camera"])
        self.assertIn("at least", line)
        # A video of another size: preview refuses; 1080 against 1088 is only padding.
        qca = SHARED / "keypoints_2d" / "openpose_body25b_pose2sim_cam01" / "Calib.qca.txt"
        rc, _, err = run("reconstruct", self.dir / "op.csv", "--camera", qca, "-o", self.dir / "j.csv", "--height",
                         "1.75", "-q", "--force")  # Balancing, not walking: refused by the gate without --force.
        self.assertEqual(rc, 0, err)
        # A 640x480 video (rendered by synth with the paper camera) with the 1088x1920 camera: refused.
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "--camera", "paper", "-o", self.dir / "s.csv",
                         "--video", self.dir / "small.avi", "-q")
        self.assertEqual(rc, 0, err)
        self.assertBadInput(["preview", self.dir / "j.csv", "--camera", qca, "--video",
                             self.dir / "small.avi", "-o", self.dir / "p", "--no-video"],
                            ["640x480", "1088x1920"])
        rc, out, err = run("preview", self.dir / "j.csv", "--camera", qca, "--video",
                           SHARED / "video" / "pose2sim_balancing_cam01.mp4", "-o", self.dir / "p2", "--no-video")
        self.assertEqual(rc, 0, err)
        self.assertIn("1080x1920", err)


class NoCalibration(CliTestCase):
    CAMERA = ("%YAML:1.0\n---\nimage_width: 1280\nimage_height: 720\ncamera_matrix: !!opencv-matrix\n   rows: 3\n"
              "   cols: 3\n   dt: d\n   data: [ 1050., 0., 639.5, 0., 1050., 359.5, 0., 0., 1. ]\n"
              "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n")

    def test_a_camera_nobody_calibrated_is_estimated_from_the_walk(self):
        # 1280x720, fx 1050, 1.3 m high, 7 m away, 70 degrees: the program is told only the image size.
        cam = self.write("phone.yaml", self.CAMERA)
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_007_04.bvh", "--camera", cam, "-o", self.dir / "t.csv", "--truth",
                         self.dir / "truth.csv", "--noise-px", "1", "--cam-height", "1.3", "--distance", "7", "--yaw",
                         "70", "-q")
        self.assertEqual(rc, 0, err)
        with open(self.dir / "truth.csv") as f:
            rows = list(csv.DictReader(f))
        def median_length(a, b):
            v = sorted(math.dist([float(r[f"{a}_{c}"]) for c in "xyz"], [float(r[f"{b}_{c}"]) for c in "xyz"])
                       for r in rows)
            return v[len(v) // 2]
        thigh, shank = median_length("LHip", "LKnee"), median_length("LKnee", "LAnkle")
        rc, out, err = run("reconstruct", self.dir / "t.csv", "--camera", "auto", "--image-size", "1280x720", "-o",
                           self.dir / "e.csv", "--thigh", thigh, "--shank", shank, "--camera-out", self.dir / "est.yaml")
        self.assertEqual(rc, 0, err)
        # The estimate written is the camera solved with: the same joints from it (to the YAML's digits).
        rc, _, err3 = run("reconstruct", self.dir / "t.csv", "--camera", self.dir / "est.yaml", "-o", self.dir / "e3.csv",
                          "--thigh", thigh, "--shank", shank, "-q")
        self.assertEqual(rc, 0, err3)
        with open(self.dir / "e.csv") as f, open(self.dir / "e3.csv") as g:
            a, b = list(csv.DictReader(f)), list(csv.DictReader(g))
        self.assertEqual(len(a), len(b))
        worst = max(abs(float(ra[k]) - float(rb[k])) for ra, rb in zip(a, b) for k in ra if k.endswith(("_x", "_y", "_z"))
                    and ra[k] and rb[k])
        self.assertLess(worst, 1e-3)
        m = re.search(r"camera estimated from the walk: focal length (\d+) px.*?, ([0-9.]+) \+- ([0-9.]+) m above the "
                      r"floor, pitched (-?[0-9.]+) \+- [0-9.]+ deg down, rolled (-?[0-9.]+)", out)
        self.assertIsNotNone(m, out)
        self.assertLess(abs(float(m.group(2)) - 1.3), 0.15)   # height
        self.assertLess(abs(float(m.group(4))), 3.0)          # pitch
        self.assertLess(abs(float(m.group(5))), 3.0)          # roll
        self.assertIn("does not determine the focal length", err)  # A straight walk at 7 m: it trades against distance.
        rc, out, err = run("eval", self.dir / "truth.csv", self.dir / "e.csv", "--json")
        self.assertEqual(rc, 0, err)
        import json
        self.assertLess(json.loads(out)["overall"]["wa_mpjpe_mm"], 45.0)
        # Without a size there is nothing to start from: said plainly.
        self.assertBadInput(["reconstruct", self.dir / "t.csv", "--camera", "auto", "-o", self.dir / "e2.csv"],
                            ["--image-size"])


class HeightWithExtrinsics(CliTestCase):
    def lowest(self, path, joint, frames=None):
        """The 5th-percentile height of a joint over the walk (its floor contacts, without the odd outlier), over
        the given frames only when some are given (the solved ones: the walker's ends out of the image are not)."""
        with open(path) as f:
            ys = sorted(float(r[f"{joint}_y"]) for r in csv.DictReader(f)
                        if r[f"{joint}_y"] not in ("", "nan") and (frames is None or r["frame"] in frames))
        return ys[len(ys) // 20]

    def frames(self, path):
        with open(path) as f:
            return {r["frame"] for r in csv.DictReader(f)}

    def test_a_wrong_height_does_not_sink_the_feet_below_a_known_floor(self):
        # The camera has extrinsics (synth places it): the floor is known. A height 12 % too tall used to fix the
        # depth and push the feet ~10 cm through the floor; weighed against the floor they stay on it, and it says so.
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_007_04.bvh", "--camera", "paper", "-o", self.dir / "t.csv",
                         "--truth", self.dir / "truth.csv", "--noise-px", "1", "--yaw", "70", "-q")
        self.assertEqual(rc, 0, err)
        with open(self.dir / "truth.csv") as f:
            rows = list(csv.DictReader(f))
        leg = sorted(math.dist([float(r[f"LHip_{c}"]) for c in "xyz"], [float(r[f"LAnkle_{c}"]) for c in "xyz"])
                     for r in rows)[len(rows) // 2]
        height = 1.12 * leg / 0.491  # Winter's thigh + shank per height, 12 % too tall.
        rc, out, err = run("reconstruct", self.dir / "t.csv", "--camera", self.dir / "t.camera.yaml", "-o",
                           self.dir / "j.csv", "--height", f"{height:.3f}")
        self.assertEqual(rc, 0, err)
        self.assertIn("the scale weighs the height against the floor", err)
        self.assertIn("scale from the floor", out)
        for joint in ("LAnkle", "RAnkle", "LToe", "RToe"):
            solved = self.frames(self.dir / "j.csv")
            truth, est = self.lowest(self.dir / "truth.csv", joint, solved), self.lowest(self.dir / "j.csv", joint)
            # The floor's scale is good to ~3 % here (the ankle's height is anthropometry's, not this rig's).
            self.assertLess(abs(est - truth), 0.05, f"{joint}: lowest {est:.3f} m, truth {truth:.3f} m")
            self.assertGreater(est, truth - 0.02, f"{joint}: lowest {est:.3f} m, below the truth's {truth:.3f} m")

    def test_a_tracker_that_puts_the_toes_low_does_not_sink_them_through_the_floor(self):
        # A real tracker's toe point sits low (the OpenPose sample's toes came out 5-9 cm under the floor, the
        # ankles on it). Here every toe is reported 25 px lower in the image than it is (the toes then came out
        # 7 cm under the floor); with the floor known they stay on it, and the ankles where they were.
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_007_04.bvh", "--camera", "paper", "-o", self.dir / "t.csv",
                         "--truth", self.dir / "truth.csv", "--noise-px", "1", "--yaw", "70", "-q")
        self.assertEqual(rc, 0, err)
        with open(self.dir / "t.csv") as f:
            rows = list(csv.DictReader(f))
        for r in rows:
            for side in "LR":
                if r[f"{side}Toe_y"]:
                    r[f"{side}Toe_y"] = str(float(r[f"{side}Toe_y"]) + 25.0)
        with open(self.dir / "low.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        rc, out, err = run("reconstruct", self.dir / "low.csv", "--camera", self.dir / "t.camera.yaml", "-o",
                           self.dir / "j.csv", "--height", "1.75", "--force")
        self.assertEqual(rc, 0, err)
        for joint in ("LToe", "RToe"):
            self.assertGreater(self.lowest(self.dir / "j.csv", joint), -0.01, f"{joint} sinks through the floor")
        for joint in ("LAnkle", "RAnkle"):
            solved = self.frames(self.dir / "j.csv")
            truth, est = self.lowest(self.dir / "truth.csv", joint, solved), self.lowest(self.dir / "j.csv", joint)
            self.assertLess(abs(est - truth), 0.05, f"{joint}: lowest {est:.3f} m, truth {truth:.3f} m")
