"""Tracker formats reconstruct to the same result as the equivalent canonical
CSV: files written here from known 3D motion (synth), and the samples in
../shared/data/keypoints_2d."""
import csv
import json

from cli_support import SHARED, MOCAP, CliTestCase, run

BODY25 = {"LHip": 12, "LKnee": 13, "LAnkle": 14, "LHeel": 21, "LToe": 19, "RHip": 9, "RKnee": 10, "RAnkle": 11,
          "RHeel": 24, "RToe": 22}
BODY25B = {"LHip": 11, "LKnee": 13, "LAnkle": 15, "LHeel": 21, "LToe": 19, "RHip": 12, "RKnee": 14, "RAnkle": 16,
           "RHeel": 24, "RToe": 22}
MEDIAPIPE = {"LHip": 23, "RHip": 24, "LKnee": 25, "RKnee": 26, "LAnkle": 27, "RAnkle": 28, "LHeel": 29, "RHeel": 30,
             "LToe": 31, "RToe": 32}
JOINTS = ["LHip", "LKnee", "LAnkle", "LToe", "RHip", "RKnee", "RAnkle", "RToe"]


class Importers(CliTestCase):
    def setUp(self):
        super().setUp()
        d = self.dir
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", d / "t.csv", "--noise-px", "0.7",
                         "--dropout", "0.05", "--seed", "9", "-q")
        self.assertEqual(rc, 0, err)
        self.rows = list(csv.DictReader(open(d / "t.csv")))
        self.fps = 1.0 / (float(self.rows[1]["time"]) - float(self.rows[0]["time"]))
        rc, _, err = run("reconstruct", d / "t.csv", "--camera", d / "t.camera.yaml", "-o", d / "ref.csv",
                         "--thigh", "0.4", "--shank", "0.39", "-q")
        self.assertEqual(rc, 0, err)
        self.ref = list(csv.reader(open(d / "ref.csv")))

    def point(self, row, j):
        if row[j + "_x"] == "" or float(row[j + "_conf"]) == 0:
            return None
        return float(row[j + "_x"]), float(row[j + "_y"])

    def assertSameReconstruction(self, tracks, *extra):
        out = self.dir / "other.csv"
        rc, _, err = run("reconstruct", tracks, "--camera", self.dir / "t.camera.yaml", "-o", out, "--thigh", "0.4",
                         "--shank", "0.39", "--fps", f"{self.fps!r}", "-q", *extra)
        self.assertEqual(rc, 0, err)
        other = list(csv.reader(open(out)))
        self.assertEqual(other[0], self.ref[0])
        self.assertEqual(len(other), len(self.ref))
        # The tracks agree to float rounding, and the solve's path may part there: positions within 0.05 mm
        # (a point misread by 1 px moves them by millimetres), the reprojection column (4 decimals) within 1e-3 px.
        worst, worst_px = 0.0, 0.0
        for a, b in zip(self.ref[1:], other[1:]):
            for k, (x, y) in enumerate(zip(a, b)):
                if self.ref[0][k] in ("filled",) or x == y:
                    continue
                if self.ref[0][k] == "reproj_err_px":
                    worst_px = max(worst_px, abs(float(x) - float(y)))
                else:
                    worst = max(worst, abs(float(x) - float(y)))
        self.assertLessEqual(worst, 5e-5)
        self.assertLessEqual(worst_px, 1e-3)

    def test_openpose_folders_body25_and_body25b_with_bystanders(self):
        for name, order in (("body25", BODY25), ("body25b", BODY25B)):
            folder = self.dir / f"op_{name}"
            folder.mkdir()
            for row in self.rows:
                subject = [0.0] * 75
                for j in JOINTS:
                    p = self.point(row, j)
                    if p:
                        subject[3 * order[j]:3 * order[j] + 3] = [p[0], p[1], 0.9]
                if name == "body25":  # MidHip between the hips, as OpenPose writes it.
                    l, r = self.point(row, "LHip"), self.point(row, "RHip")
                    if l and r:
                        subject[24:27] = [(l[0] + r[0]) / 2, (l[1] + r[1]) / 2, 0.9]
                # A bystander farther away (smaller, elsewhere in the image), listed first.
                bystander = [(0.6 * v + 900.0 if i % 3 != 2 else v) if v else 0.0 for i, v in enumerate(subject)]
                people = [{"pose_keypoints_2d": bystander}, {"pose_keypoints_2d": subject}]
                (folder / f"walk_{int(row['frame']):012d}_keypoints.json").write_text(json.dumps({"version": 1.3, "people": people}))
            self.assertSameReconstruction(folder, "--keypoints", name)
            self.assertSameReconstruction(folder)  # told apart automatically

    def test_deeplabcut_csv_three_and_four_row_headers(self):
        names = {j: n for j, n in zip(JOINTS, ["hip_left", "knee_left", "ankle_left", "toe_left", "hip_right",
                                                "knee_right", "ankle_right", "toe_right"])}
        for four in (False, True):
            path = self.dir / f"dlc{int(four)}.csv"
            with path.open("w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["scorer"] + ["DLC_test"] * 3 * len(JOINTS))
                if four:
                    w.writerow(["individuals"] + ["walker"] * 3 * len(JOINTS))
                w.writerow(["bodyparts"] + [names[j] for j in JOINTS for _ in range(3)])
                w.writerow(["coords"] + ["x", "y", "likelihood"] * len(JOINTS))
                for row in self.rows:
                    cells = [row["frame"]]
                    for j in JOINTS:
                        p = self.point(row, j)
                        cells += [repr(p[0]), repr(p[1]), "0.95"] if p else ["", "", "0.0"]
                    w.writerow(cells)
            self.assertSameReconstruction(path)

    def test_mediapipe_landmark_folder(self):
        folder = self.dir / "mp"
        folder.mkdir()
        w, h = 640, 480  # the paper camera's image
        for row in self.rows:
            lm = [None] * 33
            for j in JOINTS:
                p = self.point(row, j)
                if p:
                    lm[MEDIAPIPE[j]] = (p[0] / w, p[1] / h, 0.97)
            text = "landmarks {\n"
            for v in lm:
                x, y, vis = v if v else (0.0, 0.0, 0.0)
                text += f"  landmark {{\n    x: {x!r}\n    y: {y!r}\n    z: 0\n    visibility: {vis}\n  }}\n"
            (folder / f"frame_{int(row['frame']):06d}.pbtxt").write_text(text + "}\n")
        self.assertSameReconstruction(folder)

    def test_shared_samples_import_and_reconstruct_like_their_csv(self):
        op = SHARED / "keypoints_2d" / "openpose_body25b_pose2sim_cam01"
        rc, out, err = run("import", op, "-o", self.dir / "op.csv", "--fps", "60")
        self.assertEqual(rc, 0, err)
        self.assertIn("read as BODY_25B (", err)
        rows = list(csv.DictReader(open(self.dir / "op.csv")))
        self.assertEqual(len(rows), 100)
        cam = self.write("cam.yaml", "image_width: 1080\nimage_height: 1920\n"
                                     "camera_matrix: [1600, 0, 540, 0, 1600, 960, 0, 0, 1]\n")
        a, b = self.dir / "a.csv", self.dir / "b.csv"
        # A person balancing, not walking (the gate refuses it: the thighs do not swing in turn): --force writes it
        # whatever the gate says, and the folder and its CSV must give the same bytes.
        rc, _, err = run("reconstruct", op, "--camera", cam, "-o", a, "--fps", "60", "--height", "1.7", "-q", "--force")
        self.assertEqual(rc, 0, err)
        rc, _, err = run("reconstruct", self.dir / "op.csv", "--camera", cam, "-o", b, "--height", "1.7", "-q",
                         "--force")
        self.assertEqual(rc, 0, err)
        self.assertEqual(a.read_bytes(), b.read_bytes())
        rc, _, err = run("import", SHARED / "keypoints_2d" / "mediapipe" / "pose_landmarks.pbtxt", "-o",
                         self.dir / "mp.csv", "--camera", "paper")
        self.assertEqual(rc, 0, err)
        mp = list(csv.DictReader(open(self.dir / "mp.csv")))
        self.assertAlmostEqual(float(mp[0]["LHip_x"]), 0.51996280 * 640, places=6)
        dlc = SHARED / "keypoints_2d" / "deeplabcut" / "CollectedData_Mackenzie.csv"
        rc, _, err = run("import", dlc, "-o", self.dir / "dlc.csv", "--joint-map", "LHip=Hand,LKnee=Finger1,LAnkle=Joystick1")
        self.assertEqual(rc, 0, err)
        self.assertEqual(len(list(csv.DictReader(open(self.dir / "dlc.csv")))), 55)

    def test_a_single_openpose_body25_image_is_read_as_body25(self):
        rc, _, err = run("import", SHARED / "keypoints_2d" / "openpose_body25_single_image", "-o", self.dir / "one.csv")
        self.assertEqual(rc, 0, err)
        self.assertIn("read as BODY_25 (", err)

    def test_left_right_swaps_are_repaired_and_reported(self):
        # The tracker swaps the lower legs for 12 frames where the ankles cross.
        rows = [dict(r) for r in self.rows]
        dx = [float(r["LAnkle_x"] or "nan") - float(r["RAnkle_x"] or "nan") for r in rows]
        cross = next(f for f in range(60, len(rows) - 20) if dx[f - 1] * dx[f] < 0)
        for r in rows[cross:cross + 12]:
            for j in ("Knee", "Ankle", "Toe"):
                for c in ("_x", "_y", "_conf"):
                    r["L" + j + c], r["R" + j + c] = r["R" + j + c], r["L" + j + c]
        swapped = self.dir / "swapped.csv"
        with open(swapped, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(self.rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        self.assertSameReconstruction(swapped)
        rc, out, err = run("reconstruct", swapped, "--camera", self.dir / "t.camera.yaml", "-o", self.dir / "s.csv",
                           "--thigh", "0.4", "--shank", "0.39")
        self.assertEqual(rc, 0, err)
        first = rows[cross]["frame"]
        self.assertIn(f"Ankle frames {first}-", out)
        self.assertIn("repaired 3 left/right swaps", out)
        # --keep-swaps leaves the tracks as they are: the result differs.
        rc, out, err = run("reconstruct", swapped, "--camera", self.dir / "t.camera.yaml", "-o", self.dir / "k.csv",
                           "--thigh", "0.4", "--shank", "0.39", "--keep-swaps")
        self.assertEqual(rc, 0, err)
        self.assertNotIn("repaired", out)
        self.assertNotEqual((self.dir / "k.csv").read_text(), (self.dir / "ref.csv").read_text())

    def test_bad_tracker_files(self):
        out = self.dir / "o.csv"
        folder = self.dir / "bad_op"
        folder.mkdir()
        (folder / "f_000.json").write_text('{"people": [{"pose_keypoints_2d": [1, 2, 3]}]}')
        self.assertBadInput(["import", folder, "-o", out], ["f_000.json", "has 3 values; expected 75"], [out])
        # Fuzz regression (tests/fuzz/corpus/openpose/regression_54_values.json): 18 keypoints were read past the end.
        (folder / "f_000.json").write_text(json.dumps({"people": [{"pose_keypoints_2d": [1.0] * 54}]}))
        self.assertBadInput(["import", folder, "-o", out], ["f_000.json", "has 54 values; expected 75"], [out])
        (folder / "f_000.json").write_text('{"people": [}')
        self.assertBadInput(["import", folder, "-o", out], ["f_000.json", "not valid JSON"], [out])
        dlc = SHARED / "keypoints_2d" / "deeplabcut" / "vid1_camera-1DLC_resnet50_TESTNov4shuffle1_10filtered.csv"
        self.assertBadInput(["import", dlc, "-o", out], ["no body part looks like a leg joint", "--joint-map"], [out])
        self.assertBadInput(["import", dlc, "-o", out, "--joint-map", "LHip=nope"], ["--joint-map", "'nope'"], [out])
        # A joint map that would silently lose or merge a joint.
        self.assertBadInput(["import", dlc, "-o", out, "--joint-map", "LHip=Hand,LHip=Finger1"],
                            ["--joint-map", "LHip is mapped twice"], [out])
        self.assertBadInput(["import", dlc, "-o", out, "--joint-map", "LHip=Hand,LKnee=Hand"],
                            ["--joint-map", "'Hand' is given to both LHip and LKnee"], [out])
        self.assertBadInput(["import", dlc, "-o", out, "--joint-map", "LHip="],
                            ["--joint-map", "names no tracker point"], [out])
        mp = SHARED / "keypoints_2d" / "mediapipe" / "pose_landmarks.pbtxt"
        self.assertBadInput(["import", mp, "-o", out], ["image size"], [out])


if __name__ == "__main__":
    import unittest
    unittest.main()
