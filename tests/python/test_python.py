"""The Python bindings, `gaitlift batch` and the dask runner (#21), through
the package built in build/python and the executable."""
import csv
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

BIN = os.environ["GAITLIFT_BIN"]
PYDIR = os.environ["GAITLIFT_PYTHON_DIR"]
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "support"))
from testdata import DATA, SOURCE  # noqa: E402
sys.path.insert(0, PYDIR)
import gaitlift  # noqa: E402

# Held-out walks (not on the bench's tuning list) that the repository carries.
WALKS = ["cmu_ccrig_007_04", "cmu_ccrig_002_01", "cmu_cgspeedmax_131_01"]
PROCEDURAL = "walk_procedural"  # assets/demo: the project's own gait model.


def run(*args, **kw):
    p = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True, **kw)
    return p.returncode, p.stdout, p.stderr


class Base(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="gaitlift_py_")
        self.dir = pathlib.Path(self._tmp.name)

    def tearDown(self):
        self._tmp.cleanup()

    def walk(self, name, **synth):
        extra = [x for k, v in synth.items() for x in (f"--{k.replace('_', '-')}", v)]
        src = SOURCE / "assets" / "demo" / f"{name}.bvh" if name == PROCEDURAL else DATA / "mocap" / f"{name}.bvh"
        rc, _, err = run("synth", src, "-o", self.dir / f"{name}.csv", "--truth",
                         self.dir / f"{name}_truth.csv", "--noise-px", "1", "-q", *extra)
        self.assertEqual(rc, 0, err)
        return self.dir / f"{name}.csv", self.dir / f"{name}.camera.yaml"


class Bindings(Base):
    def test_reconstruct_from_numpy_gives_the_command_lines_joints(self):
        tracks_csv, cam = self.walk("cmu_ccrig_007_04")
        rc, _, err = run("reconstruct", tracks_csv, "--camera", cam, "-o", self.dir / "cli.csv", "--thigh", "0.45",
                         "--shank", "0.46", "-q")
        self.assertEqual(rc, 0, err)
        # The tracks as numpy arrays, read here from the CSV (NaN where empty).
        with open(tracks_csv) as f:
            rows = list(csv.DictReader(f))
        tracks = {}
        for j in ("LHip", "LKnee", "LAnkle", "LToe", "RHip", "RKnee", "RAnkle", "RToe"):
            tracks[j] = np.array([[float(r[f"{j}_x"] or "nan"), float(r[f"{j}_y"] or "nan")] for r in rows])
        times = np.array([float(r["time"]) for r in rows])
        frames = [int(r["frame"]) for r in rows]
        joints = gaitlift.reconstruct(tracks, times, camera=cam, thigh=0.45, shank=0.46, frames=frames)
        with open(self.dir / "cli.csv") as f:
            cli = list(csv.DictReader(f))
        self.assertEqual(list(joints.frames), [int(r["frame"]) for r in cli])
        for j, a in joints.items():
            b = np.array([[float(r[f"{j}_{c}"]) for c in "xyz"] for r in cli])
            self.assertLess(np.abs(a - b).max(), 1e-9, j)
        self.assertTrue(joints.report["quality"]["passed"])
        q = joints.report["quality"]
        self.assertEqual(q["frames"], len(joints.frames))
        self.assertLessEqual(q["frames_ankle_outside"], q["frames_ankle_unseen"])
        self.assertLessEqual(q["frames_ankle_unseen"], q["frames"])
        self.assertAlmostEqual(joints.report["thigh_m"], 0.45)
        # A camera given as a dict reads as the file does.
        intr = {"image_width": 640, "image_height": 480, "camera_matrix": [[922.2, 0, 322.5], [0, 913.5, 232.5], [0, 0, 1]],
                "distortion_coefficients": [0, 0, 0, 0, 0]}
        j2 = gaitlift.reconstruct(tracks, times, camera=intr, height=1.7)
        self.assertEqual(j2["LKnee"].shape[1], 3)
        self.assertEqual(j2.report["world_source"], "level camera assumed, floor from the feet")

    def test_readers_writers_and_diff_match_the_command_line(self):
        tracks_csv, cam = self.walk("cmu_ccrig_002_01")
        tracks = gaitlift.read_tracks(tracks_csv)
        self.assertIn("LKnee", tracks)
        joints = gaitlift.reconstruct(tracks, camera=cam, height=1.75)
        rc, _, err = run("convert", tracks_csv, "--camera", cam, "--height", "1.75", "-o", self.dir / "cli.bvh", "-o",
                         self.dir / "cli.glb", "-q")
        self.assertEqual(rc, 0, err)
        gaitlift.write_bvh(self.dir / "py.bvh", joints)
        gaitlift.write_gltf(self.dir / "py.glb", joints)
        self.assertEqual((self.dir / "py.bvh").read_bytes(), (self.dir / "cli.bvh").read_bytes())
        self.assertEqual((self.dir / "py.glb").read_bytes(), (self.dir / "cli.glb").read_bytes())
        self.assertTrue(gaitlift.diff(self.dir / "py.bvh", self.dir / "cli.bvh").equal)
        driven = gaitlift.retarget(joints, skeleton="cmu")
        self.assertEqual(driven["LKnee"].shape, joints["LKnee"].shape)
        # A MediaPipe folder, sized by the camera.
        mp = gaitlift.read_tracks(DATA / "keypoints_2d" / "mediapipe_sports2d_walk", image_size=(1768, 994))
        self.assertEqual(len(mp.frames), 230)
        self.assertTrue(any("no detection" in w for w in mp.warnings))

    def test_errors_are_exceptions_with_the_command_lines_messages(self):
        tracks_csv, cam = self.walk("cmu_ccrig_002_01")
        tracks = gaitlift.read_tracks(tracks_csv)
        with self.assertRaises(gaitlift.InputError) as e:
            gaitlift.reconstruct(tracks, camera=self.dir / "none.yaml")
        self.assertIn("none.yaml: cannot open", str(e.exception))
        with self.assertRaises(gaitlift.InputError):
            gaitlift.reconstruct({"LKnee": np.zeros((5, 3))}, camera=cam)
        with self.assertRaises(gaitlift.InputError) as e:
            gaitlift.reconstruct(tracks, camera=cam, no_such_option=1)
        self.assertIn("no_such_option", str(e.exception))
        # Not a walking person: the quality gate.
        shuffled = {k: v[np.random.default_rng(5).permutation(len(v))] for k, v in tracks.items()}
        with self.assertRaises(gaitlift.QualityGateError) as e:
            gaitlift.reconstruct(shuffled, tracks.times, camera=cam, thigh=0.45, shank=0.45)
        self.assertIn("quality gate", str(e.exception))
        forced = gaitlift.reconstruct(shuffled, tracks.times, camera=cam, thigh=0.45, shank=0.45, force=True)
        self.assertFalse(forced.report["quality"]["passed"])


class Batch(Base):
    def manifest(self):
        lines = ["tracks,camera,output,height"]
        for w in WALKS + [PROCEDURAL]:
            t, c = self.walk(w)
            lines.append(f"{t.name},{c.name},clips/{w}.bvh,1.7")
        (self.dir / "broken.csv").write_text("frame,LHip_x\n0,abc\n")
        shutil.copy(self.dir / f"{WALKS[0]}.camera.yaml", self.dir / "broken.camera.yaml")
        lines.insert(3, "broken.csv,broken.camera.yaml,clips/broken.bvh,1.7")
        (self.dir / "m.csv").write_text("\n".join(lines) + "\n")
        return self.dir / "m.csv", len(lines) - 2

    def test_batch_converts_the_good_rows_reports_the_broken_one_and_resumes(self):
        m, good = self.manifest()
        rc, out, err = run("batch", m, "-o", self.dir / "out", "--jobs", "2")
        self.assertNotEqual(rc, 0)
        self.assertIn("row 3 (", err)
        report = json.loads((self.dir / "out" / "batch_report.json").read_text())
        status = {r["row"]: r for r in report["rows"]}
        self.assertEqual(status[3]["status"], "failed")
        self.assertEqual(status[3]["exit_code"], 2)
        self.assertIn("broken.csv", status[3]["message"])
        self.assertEqual(report["summary"]["ok"], good)
        bvhs = sorted(p.name for p in (self.dir / "out" / "clips").glob("*.bvh"))
        self.assertEqual(len(bvhs), good)
        # Re-run: the converted rows are skipped; one row alone, for a job array.
        rc, _, _ = run("batch", m, "-o", self.dir / "out")
        again = json.loads((self.dir / "out" / "batch_report.json").read_text())
        self.assertEqual(again["summary"]["skipped"], good)
        rc, _, _ = run("batch", m, "-o", self.dir / "one", "--row", "1")
        self.assertEqual(rc, 0)
        self.assertTrue((self.dir / "one" / "batch_report.row-1.json").exists())
        # The dask runner: a LocalCluster of two workers, the same files byte for byte.
        env = dict(os.environ, PYTHONPATH=PYDIR)
        p = subprocess.run([sys.executable, "-m", "gaitlift.dask", str(m), "-o", str(self.dir / "dask"),
                            "--local-workers", "2"], capture_output=True, text=True, env=env, cwd=self.dir, timeout=600)
        self.assertEqual(p.returncode, 1, p.stderr)
        for name in bvhs:
            self.assertEqual((self.dir / "dask" / "clips" / name).read_bytes(),
                             (self.dir / "out" / "clips" / name).read_bytes(), name)
        dask_report = json.loads((self.dir / "dask" / "batch_report.json").read_text())
        self.assertEqual([(r["row"], r["status"], r["exit_code"]) for r in dask_report["rows"]],
                         [(r["row"], r["status"], r["exit_code"]) for r in report["rows"]])


class Import(unittest.TestCase):
    def test_the_interpreter_on_the_path_imports_the_package(self):
        # `python3` as a user types it (here perhaps not Debian's), with PYTHONPATH=build/python.
        p = subprocess.run(["python3", "-c", "import gaitlift, numpy; print(gaitlift.reconstruct.__doc__[:20])"],
                           capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=PYDIR))
        self.assertEqual(p.returncode, 0, p.stderr)


if __name__ == "__main__":
    unittest.main()
