"""The quality gate (#19): a fit that cannot be a walking person exits 4 and
writes nothing; --force writes it with a warning; a good walk passes. Real
tracker output as it comes (#22): frames with no detection and frame numbers
the tracker skipped are missing observations, and an identity switch is
found and the longest stretch of one person solved."""
import csv
import json
import re
import os
import random
import shutil

from cli_support import MOCAP, SHARED, CliTestCase, run


class QualityGate(CliTestCase):
    def setUp(self):
        super().setUp()
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", self.dir / "good.csv", "--noise-px", "1", "-q")
        self.assertEqual(rc, 0, err)
        with open(self.dir / "good.csv") as f:
            rows = list(csv.reader(f))
        self.header, self.rows = rows[0], rows[1:]
        self.col = {c: i for i, c in enumerate(self.header)}
        self.camera = self.dir / "good.camera.yaml"

    def tracks(self, name, rows):
        with open(self.dir / name, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(self.header)
            w.writerows(rows)
        return self.dir / name

    def assertRefused(self, tracks, *extra, must_contain=()):
        out = self.dir / "j.csv"
        listing = sorted(os.listdir(self.dir))
        rc, stdout, err = run("reconstruct", tracks, "--camera", self.camera, "-o", out, "--thigh", "0.45",
                              "--shank", "0.45", "-q", *extra)
        self.assertEqual(rc, 4, f"{tracks.name}: exit {rc}\n{stdout}\n{err}")
        errors = [l for l in err.splitlines() if l.startswith("error: ")]
        self.assertEqual(len(errors), 1, err)
        self.assertIn("quality gate", errors[0])
        for m in must_contain:
            self.assertIn(m, errors[0])
        self.assertFalse(out.exists())
        self.assertEqual(sorted(os.listdir(self.dir)), listing, "files appeared")
        return errors[0]

    def test_a_good_walk_passes(self):
        rc, out, err = run("reconstruct", self.dir / "good.csv", "--camera", self.camera, "-o", self.dir / "j.csv",
                           "--thigh", "0.45", "--shank", "0.45")
        self.assertEqual(rc, 0, err)
        self.assertIn("a walking person", out)
        self.assertTrue((self.dir / "j.csv").exists())
        self.assertNotIn("an ankle is not seen", err)

    def test_ankles_unseen_in_much_of_the_walk_are_warned_of(self):
        # The feet (ankle, toe, heel) untracked in the frames from 3/10 to 6/10 of the walk: the fit passes and says
        # that its lower legs there are guessed; in a tenth of the walk it does not (a detector's misses).
        n = len(self.rows)
        feet = {i for c, i in self.col.items() if c.split("_")[0] in ("LAnkle", "RAnkle", "LToe", "RToe", "LHeel", "RHeel")}
        for (a, b), said in (((3, 6), True), ((3, 4), False)):
            rows = [["" if n * a // 10 <= k < n * b // 10 and i in feet else v for i, v in enumerate(r)]
                    for k, r in enumerate(self.rows)]
            rc, out, err = run("reconstruct", self.tracks("feet.csv", rows), "--camera", self.camera, "-o",
                               self.dir / "j.csv", "--thigh", "0.45", "--shank", "0.45")
            self.assertEqual(rc, 0, err)
            m = re.search(r"warning: an ankle is not seen in (\d+) % of the frames written(.*)$", err, re.M)
            self.assertEqual(m is not None, said, err)
            if said:  # The share of the frames written with an ankle missing (the walk's own misses too).
                with open(self.dir / "j.csv") as f:
                    written = {r["frame"] for r in csv.DictReader(f)}
                ankles = [self.col["LAnkle_x"], self.col["RAnkle_x"]]
                unseen = sum(1 for r in rows if r[0] in written and not all(r[i] for i in ankles))
                self.assertLessEqual(abs(int(m.group(1)) - 100 * unseen / len(written)), 0.51, err)
                self.assertIn("keep the feet in view", m.group(2))

    def test_tracks_noisier_than_said_pass(self):
        # A 4 px detector with the default --noise-px 1 is noisy, not a non-walker.
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", self.dir / "n4.csv", "--noise-px", "4", "-q")
        self.assertEqual(rc, 0, err)
        rc, out, err = run("reconstruct", self.dir / "n4.csv", "--camera", self.dir / "n4.camera.yaml", "-o",
                           self.dir / "j.csv", "--thigh", "0.45", "--shank", "0.45")
        self.assertEqual(rc, 0, err)

    def test_random_points_are_refused(self):
        rng = random.Random(3)
        rows = [[r[0], r[1]] + [f"{rng.uniform(0, 640):.3f}" if self.header[i].endswith("_x") else
                                f"{rng.uniform(0, 480):.3f}" if self.header[i].endswith("_y") else r[i]
                                for i in range(2, len(r))] for r in self.rows]
        self.assertRefused(self.tracks("random.csv", rows), must_contain=["RMS reprojection", "check the camera file"])

    def test_shuffled_frames_are_refused(self):
        points = [r[2:] for r in self.rows]
        random.Random(5).shuffle(points)
        rows = [[r[0], r[1]] + p for r, p in zip(self.rows, points)]
        self.assertRefused(self.tracks("shuffled.csv", rows))

    def test_a_pose_held_still_is_refused(self):
        # One frame's points, repeated with 1 px of noise: a person who does not walk (the thighs do not swing in turn).
        rng = random.Random(7)
        full = next(r for r in self.rows if all(r[i] for i in range(2, len(r))))
        rows = [[r[0], r[1]] + [f"{float(v) + rng.gauss(0, 1):.3f}" if self.header[i].endswith(("_x", "_y")) else v
                                for i, v in enumerate(full) if i >= 2] for r in self.rows]
        line = self.assertRefused(self.tracks("still.csv", rows), must_contain=["the thighs do not swing in turn"])
        self.assertNotIn("check the camera file", line)

    def test_one_leg_three_times_the_other_is_refused(self):
        # Far enough that the long leg stays in the image (else it is tracks for another camera: exit 2).
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", self.dir / "far.csv", "--noise-px", "1",
                         "--distance", "14", "-q")
        self.assertEqual(rc, 0, err)
        with open(self.dir / "far.csv") as f:
            far = list(csv.reader(f))[1:]
        self.camera = self.dir / "far.camera.yaml"
        rows = []
        for r in far:
            r = list(r)
            if r[self.col["LHip_x"]]:
                hx, hy = float(r[self.col["LHip_x"]]), float(r[self.col["LHip_y"]])
                for j in ("LKnee", "LAnkle", "LToe"):
                    if r[self.col[j + "_x"]]:
                        r[self.col[j + "_x"]] = f"{hx + 3 * (float(r[self.col[j + '_x']]) - hx):.3f}"
                        r[self.col[j + "_y"]] = f"{hy + 3 * (float(r[self.col[j + '_y']]) - hy):.3f}"
            rows.append(r)
        line = self.assertRefused(self.tracks("bigleg.csv", rows))
        self.assertIn("length ratio", line)

    def hips_only(self, hidden):
        """The rows with only the hips seen in the frames `hidden` (the legs below the image's edge)."""
        rows = []
        for k, r in enumerate(self.rows):
            r = list(r)
            if hidden(k):
                for c, i in self.col.items():
                    if c[:-2] in ("LKnee", "LAnkle", "LToe", "LHeel", "RKnee", "RAnkle", "RToe", "RHeel") or \
                            c[:-5] in ("LKnee", "LAnkle", "LToe", "LHeel", "RKnee", "RAnkle", "RToe", "RHeel"):
                        r[i] = ""
            rows.append(r)
        return rows

    def test_legs_mostly_out_of_the_image_are_refused(self):
        # Only the hips from the first tenth to the last (the legs below the image's edge): 35 % of the leg and foot
        # points seen.
        n = len(self.rows)
        rows = self.hips_only(lambda k: n // 10 <= k < n - n // 10)
        line = self.assertRefused(self.tracks("hips.csv", rows), must_contain=["of the leg points are seen"])
        self.assertNotIn("check the camera file", line)  # The tracks fit; too little of the legs is seen.
        # Legs seen in the first half (59 %): passes.
        half = [list(r) if k < n // 2 else rows[k] for k, r in enumerate(self.rows)]
        rc, out, err = run("reconstruct", self.tracks("half.csv", half), "--camera", self.camera, "-o",
                           self.dir / "j.csv", "--thigh", "0.45", "--shank", "0.45")
        self.assertEqual(rc, 0, err)
        self.assertIn("% of the leg points seen; a walking person", out)

    def test_the_frames_at_the_ends_with_the_legs_out_of_the_image_are_left_out(self):
        # Only the hips after the first fifth: those frames are solved (the hips' path) but not written (the legs out
        # of the image can only be extrapolated), and the warning names them.
        n = len(self.rows)
        rows = self.hips_only(lambda k: k >= n // 5)
        rc, out, err = run("reconstruct", self.tracks("hips.csv", rows), "--camera", self.camera, "-o",
                           self.dir / "j.csv", "--thigh", "0.45", "--shank", "0.45")
        self.assertEqual(rc, 0, err)
        legs = [self.col[j + "_x"] for j in ("LHip", "LKnee", "LAnkle", "RHip", "RKnee", "RAnkle")]
        mostly = [k for k, r in enumerate(rows) if sum(1 for i in legs if r[i]) >= 4]
        self.assertLess(mostly[-1], n // 5)
        first, end = rows[mostly[0]][0], rows[mostly[-1]][0]
        self.assertIn(f" {rows[mostly[-1] + 1][0]}..", err)
        self.assertIn("less than two thirds of the legs' points are in view (walking into or out of the image): "
                      f"solved with the rest but not written, their legs could only be extrapolated; writing frames "
                      f"{first}..{end}", err)
        with open(self.dir / "j.csv") as f:
            frames = [r["frame"] for r in csv.DictReader(f)]
        self.assertEqual((frames[0], frames[-1], len(frames)), (first, end, mostly[-1] - mostly[0] + 1))

    def test_the_stretch_solved_sees_each_leg_joint(self):
        # In view for the first fifth, out of view for 1.5 s, then back with the feet below the image: the longer
        # stretch after has no ankle, so the first is solved. With a knee unseen in the first too, neither can be:
        # exit 2, one line naming the joints and frames, nothing written.
        n = len(self.rows)
        times = [float(r[self.col["time"]]) for r in self.rows]
        first_end = n // 5
        back = next(k for k in range(first_end, n) if times[k] - times[first_end] >= 1.5)
        self.assertGreater(n - back, first_end)
        feet = ("LAnkle", "LToe", "LHeel", "RAnkle", "RToe", "RHeel")
        rows = []
        for k, r in enumerate(self.rows):
            r = list(r)
            for c, i in self.col.items():
                joint = c.rsplit("_", 1)[0]
                if c in ("frame", "time"):
                    continue
                if first_end <= k < back or (k >= back and joint in feet):
                    r[i] = ""
            rows.append(r)
        rc, out, err = run("reconstruct", self.tracks("feet_later.csv", rows), "--camera", self.camera, "-o",
                           self.dir / "j.csv", "--thigh", "0.45", "--shank", "0.45")
        self.assertEqual(rc, 0, err)
        self.assertIn("the longest stretch in view with each leg's hip, knee and ankle seen", err)
        with open(self.dir / "j.csv") as f:
            frames = [int(r["frame"]) for r in csv.DictReader(f)]
        self.assertLess(frames[-1], int(self.rows[first_end][0]))
        for r in rows[:first_end]:
            for c in ("RKnee_x", "RKnee_y", "RKnee_conf"):
                r[self.col[c]] = ""
        out = self.dir / "none.json"
        listing = sorted(os.listdir(self.dir))
        rc, _, err = run("reconstruct", self.tracks("no_whole.csv", rows), "--camera", self.camera, "-o", out,
                         "--thigh", "0.45", "--shank", "0.45", "-q")
        self.assertEqual(rc, 2, err)
        errors = [l for l in err.splitlines() if l.startswith("error: ")]
        self.assertEqual(len(errors), 1, err)
        self.assertIn("no_whole.csv", errors[0])
        self.assertIn("LAnkle RAnkle: no point in frames", errors[0])
        self.assertFalse(out.exists())
        self.assertEqual(sorted(os.listdir(self.dir)), sorted(listing + ["no_whole.csv"]))

    def test_an_impossible_frame_rate_is_refused(self):
        rows = [[r[0], ""] + r[2:] for r in self.rows]
        self.assertRefused(self.tracks("notime.csv", rows), "--fps", "100000", must_contain=["RMS reprojection"])

    def test_force_writes_with_a_warning(self):
        points = [r[2:] for r in self.rows]
        random.Random(5).shuffle(points)
        tracks = self.tracks("shuffled.csv", [[r[0], r[1]] + p for r, p in zip(self.rows, points)])
        rc, out, err = run("reconstruct", tracks, "--camera", self.camera, "-o", self.dir / "j.csv", "--thigh", "0.45",
                           "--shank", "0.45", "-q", "--force")
        self.assertEqual(rc, 0, err)
        self.assertIn("quality gate failed, written anyway (--force)", err)
        self.assertTrue((self.dir / "j.csv").exists())

    def test_convert_refuses_too(self):
        rows = [[r[0], ""] + r[2:] for r in self.rows]
        tracks = self.tracks("notime.csv", rows)
        rc, out, err = run("convert", tracks, "--camera", self.camera, "-o", self.dir / "w.bvh", "-o",
                           self.dir / "w.glb", "--height", "1.7", "--fps", "100000", "-q")
        self.assertEqual(rc, 4, err)
        self.assertFalse((self.dir / "w.bvh").exists() or (self.dir / "w.glb").exists())


class RealTrackerOutput(CliTestCase):
    """MediaPipe Pose on the Sports2D demo video (../shared/data, see PROVENANCE.md)."""

    def camera(self):
        return self.write("s2d.yaml", "%YAML:1.0\n---\nimage_width: 1768\nimage_height: 994\n"
                          "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                          "   data: [ 2520.0897058227038, 0., 884., 0., 2520.0897058227038, 497., 0., 0., 1. ]\n"
                          "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n"
                          "   data: [ 0., 0., 0., 0. ]\n")

    def test_frames_without_a_detection_and_skipped_frames_are_missing(self):
        walk = SHARED / "keypoints_2d" / "mediapipe_sports2d_walk"
        rc, out, err = run("convert", walk, "--camera", self.camera(), "-o", self.dir / "w.bvh", "--height", "1.65")
        self.assertEqual(rc, 0, err)
        self.assertIn("69 of 230 frames have no detection", err)
        # The same folder with two frames removed: their numbers are missing frames, filled.
        gappy = self.dir / "gappy"
        shutil.copytree(walk, gappy)
        for n in (120, 121):
            (gappy / f"frame_{n:06d}.pbtxt").unlink()
        rc, out, err = run("convert", gappy, "--camera", self.camera(), "-o", self.dir / "w2.bvh", "--height", "1.65")
        self.assertEqual(rc, 0, err)
        self.assertIn("2 missing frame numbers", err)

    def test_an_identity_switch_is_found_and_one_person_solved(self):
        # Frames 158-168 follow a man on a box, 170-200 the walking woman.
        full = SHARED / "keypoints_2d" / "mediapipe_sports2d_fullframe"
        rc, out, err = run("reconstruct", full, "--camera", self.camera(), "-o", self.dir / "j.csv", "--height", "1.65",
                           "--frames", "158:200")
        self.assertEqual(rc, 0, err)
        self.assertIn("the tracked person changes at frame 170", err)
        self.assertIn("solving frames 170..200", err)
        with open(self.dir / "j.csv") as f:
            frames = [int(r["frame"]) for r in csv.DictReader(f)]
        self.assertEqual((frames[0], frames[-1]), (170, 200))


class SharedLengths(CliTestCase):
    def test_segments_of_a_long_walk_share_one_set_of_limb_lengths(self):
        # 24 s at 60 fps, solved in 8 s segments with the lengths free (scale from the floor).
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", self.dir / "t.csv", "--noise-px", "1",
                         "--repeat-to", "1440", "--path", "circle", "--radius", "4", "--distance", "9", "--keep-offscreen",
                         "-q")
        self.assertEqual(rc, 0, err)
        rc, out, err = run("reconstruct", self.dir / "t.csv", "--camera", self.dir / "t.camera.yaml", "-o",
                           self.dir / "j.csv", "--segment", "8")
        self.assertEqual(rc, 0, err)
        self.assertIn("segments share the median of theirs", err)
        self.check_one_length(self.dir / "j.csv")

    def test_a_long_walk_takes_its_lengths_from_eight_segments_spread_over_it(self):
        # 33 s in 2.5 s segments (with their overlaps about 20 of them); the first pass solves 8, spread from the first to the last.
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", self.dir / "t.csv", "--noise-px", "1",
                         "--repeat-to", "2000", "--path", "circle", "--radius", "4", "--distance", "9", "--keep-offscreen",
                         "-q")
        self.assertEqual(rc, 0, err)
        rc, out, err = run("reconstruct", self.dir / "t.csv", "--camera", self.dir / "t.camera.yaml", "-o",
                           self.dir / "j.csv", "--segment", "2.5")
        self.assertEqual(rc, 0, err)
        m = re.search(r"the (\d+) segments share the median of 8 spread over the input", err)
        self.assertIsNotNone(m, err)
        self.assertGreater(int(m.group(1)), 8)
        self.check_one_length(self.dir / "j.csv")

    def check_one_length(self, joints):
        with open(joints) as f:
            rows = list(csv.DictReader(f))
        def length(r, a, b):
            return sum((float(r[f"{a}_{c}"]) - float(r[f"{b}_{c}"])) ** 2 for c in "xyz") ** 0.5
        for a, b in (("LHip", "LKnee"), ("RKnee", "RAnkle")):
            values = [length(r, a, b) for r in rows]
            self.assertLess(max(values) - min(values), 1e-5, (a, b))  # One length over every segment and seam.


class FeetOutOfTheFit(CliTestCase):
    def test_a_toe_the_fit_rejects_keeps_a_foot_length(self):
        # A camera 3 m from the walk, 1.8 m high: the legs leave the image and the fit goes wrong; the toe points
        # it then rejects as outliers left the toe's length free, and it came out 14.6 m long.
        rc, _, err = run("synth", MOCAP / "bandai_2_walk-turn-left_elderly_001.bvh", "-o", self.dir / "t.csv",
                         "--noise-px", "1", "--seed", "30", "--yaw", "120", "--cam-height", "1.8", "--pitch", "10",
                         "--distance", "3", "-q")
        self.assertEqual(rc, 0, err)
        rc, _, err = run("reconstruct", self.dir / "t.csv", "--camera", self.dir / "t.camera.yaml", "-o",
                         self.dir / "j.csv", "--thigh", "0.39", "--shank", "0.41", "--force", "-q")
        self.assertIn(rc, (0, 4), err)
        with open(self.dir / "j.csv") as f:
            rows = list(csv.DictReader(f))
        toe = max(sum((float(r[f"{s}Ankle_{c}"]) - float(r[f"{s}Toe_{c}"])) ** 2 for c in "xyz") ** 0.5
                  for r in rows for s in "LR")
        self.assertLess(toe, 0.4)  # 0.12-0.24 of a 0.8 m leg, and a margin.


class GivenLengthsAndADetector(CliTestCase):
    """--thigh/--shank from a tape measure, tracks from a detector whose joint centres lie elsewhere (synth's
    --detector-bias): held exactly, a bone that looks shorter can only turn out of the image plane."""

    def setUp(self):
        super().setUp()
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_007_04.bvh", "-o", self.dir / "t.csv", "--truth",
                         self.dir / "truth.csv", "--yaw", "90", "--keep-offscreen", "--noise-px", "1",
                         "--detector-bias", "0.02", "--seed", "1", "-q")
        self.assertEqual(rc, 0, err)
        with open(self.dir / "truth.csv") as f:
            rows = list(csv.DictReader(f))
        def median_length(a, b):
            values = sorted(sum((float(r[f"{s}{a}_{c}"]) - float(r[f"{s}{b}_{c}"])) ** 2 for c in "xyz") ** 0.5
                            for r in rows for s in "LR")
            return values[len(values) // 2]
        self.thigh, self.shank = median_length("Hip", "Knee"), median_length("Knee", "Ankle")

    def solve(self, name, *extra):
        rc, out, err = run("reconstruct", self.dir / "t.csv", "--camera", self.dir / "t.camera.yaml", "-o",
                           self.dir / name, "--thigh", f"{self.thigh:.4f}", "--shank", f"{self.shank:.4f}", *extra)
        self.assertEqual(rc, 0, err)
        summary = out + err
        m = re.search(r"limbs: thigh ([0-9.]+) m, shank ([0-9.]+) m", summary)
        self.assertIsNotNone(m, summary)
        rc, out, err = run("eval", self.dir / "truth.csv", self.dir / name, "--json")
        self.assertEqual(rc, 0, err)
        return float(m.group(1)), float(m.group(2)), json.loads(out)["overall"]["mpjpe_mm"], summary

    def test_a_loose_thigh_share_takes_the_tracks_proportions_and_halves_the_error(self):
        thigh, shank, exact_mm, _ = self.solve("exact.csv")
        self.assertAlmostEqual(thigh, self.thigh, places=4)
        self.assertAlmostEqual(shank, self.shank, places=4)
        thigh, shank, loose_mm, _ = self.solve("loose.csv", "--prior-thigh-ratio-sigma", "0.01")
        self.assertAlmostEqual(thigh + shank, self.thigh + self.shank, places=3)  # The leg stays as given.
        given_ratio = self.thigh / (self.thigh + self.shank)
        self.assertLess(thigh / (thigh + shank), 0.98 * given_ratio)  # The biased tracks' thigh looks shorter.
        self.assertLess(loose_mm, 0.75 * exact_mm, (exact_mm, loose_mm))  # Measured: 143 -> 88 mm.

    def test_segments_share_the_loose_thigh_share(self):
        _, _, _, err = self.solve("seg.csv", "--prior-thigh-ratio-sigma", "0.01", "--segment", "2")
        self.assertIn("segments share the median of theirs", err)
        SharedLengths.check_one_length(self, self.dir / "seg.csv")

    def test_a_negative_spread_is_bad_input(self):
        self.assertBadInput(["reconstruct", self.dir / "t.csv", "--camera", self.dir / "t.camera.yaml", "-o",
                             self.dir / "x.csv", "--thigh", "0.45", "--shank", "0.5", "--prior-thigh-ratio-sigma",
                             "-1"], ["--prior-thigh-ratio-sigma"], outputs=[self.dir / "x.csv"])
