"""Reliability through the executable: a convert killed mid-write leaves the
previous outputs intact and no temporary behind; identical inputs give
identical bytes, with any thread count."""
import os
import pathlib
import signal
import subprocess
import time

from cli_support import BIN, MOCAP, CliTestCase, run


class Reliability(CliTestCase):
    def setUp(self):
        super().setUp()
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", self.dir / "t.csv", "--noise-px", "1", "-q")
        self.assertEqual(rc, 0, err)
        self.args = ["convert", self.dir / "t.csv", "--camera", self.dir / "t.camera.yaml", "--thigh", "0.4", "--shank",
                     "0.39", "-q"]

    def test_killed_mid_write_leaves_the_old_files_and_no_temporary(self):
        out_dir = self.dir / "out"
        out_dir.mkdir()
        bvh, glb, gltf = out_dir / "w.bvh", out_dir / "w.glb", out_dir / "w.gltf"
        for f in (bvh, glb, gltf):
            f.write_text("previous version\n")
        before = sorted(os.listdir(out_dir))
        env = dict(os.environ, GAITLIFT_TEST_PAUSE_BEFORE_RENAME_MS="3000")
        p = subprocess.Popen([BIN, *map(str, self.args), "-o", str(bvh), "-o", str(glb), "-o", str(gltf)], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        # Wait until the solve is done and the temporaries are written (the process sleeps there).
        deadline = time.time() + 60
        while time.time() < deadline:
            try:
                fds = os.listdir(f"/proc/{p.pid}/fd")
                targets = [os.readlink(f"/proc/{p.pid}/fd/{fd}") for fd in fds]
            except OSError:
                targets = []
            if sum(1 for t in targets if str(out_dir) in t) >= 3:
                break
            time.sleep(0.02)
        else:
            p.kill()
            self.fail("convert never reached the write")
        os.kill(p.pid, signal.SIGKILL)
        p.wait()
        self.assertEqual(p.returncode, -signal.SIGKILL)
        self.assertEqual(sorted(os.listdir(out_dir)), before, "a temporary was left behind")
        for f in (bvh, glb, gltf):
            self.assertEqual(f.read_text(), "previous version\n", f"{f.name} was changed")
        # Not killed, the same command replaces all of them.
        rc, _, err = run(*self.args, "-o", bvh, "-o", glb, "-o", gltf)
        self.assertEqual(rc, 0, err)
        self.assertTrue(bvh.read_text().startswith("HIERARCHY"))
        self.assertEqual(sorted(os.listdir(out_dir)), sorted(before + ["w.bin"]))

    def test_identical_bytes_run_after_run_and_across_threads(self):
        outs = []
        for i, threads in enumerate(("1", "1", "2", "0")):  # 0: one per core, the default.
            b, g = self.dir / f"r{i}.bvh", self.dir / f"r{i}.glb"
            rc, _, err = run(*self.args, "-o", b, "-o", g, "--threads", threads, "--segment", "2")
            self.assertEqual(rc, 0, err)
            outs.append((b.read_bytes(), g.read_bytes()))
        self.assertEqual(outs[0], outs[1])
        self.assertEqual(outs[0], outs[2])
        self.assertEqual(outs[0], outs[3])


if __name__ == "__main__":
    import unittest
    unittest.main()


class WalkingInPlace(CliTestCase):
    """A treadmill walk has no direction of travel; noise in the range
    estimate once read as travel in two heading windows and turned one
    900-frame stretch's heading 90 degrees: its solve converged to a mirrored
    pose (pelvis 2 mm wide, 651 of 7,200 points outliers) at the iteration
    cap. The stretch is frames 21,750-22,649 of the speed benchmark's
    treadmill walk (scripts/bench), with synth's default noise draw."""

    def test_a_stretch_of_walking_in_place_keeps_its_heading(self):
        import importlib.machinery
        import importlib.util
        source = pathlib.Path(os.environ.get("GAITLIFT_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
        loader = importlib.machinery.SourceFileLoader("make_demo", str(source / "scripts" / "make-demo"))
        demo = importlib.util.module_from_spec(importlib.util.spec_from_loader("make_demo", loader))
        loader.exec_module(demo)
        demo.SECONDS = 22650 / demo.FPS
        demo.STRIDE_M = 0.0  # In place.
        demo.write_bvh(self.dir / "walk.bvh")
        rc, _, err = run("synth", self.dir / "walk.bvh", "--camera", "paper", "-o", self.dir / "t.csv", "--noise-px", "1",
                         "--keep-offscreen", "-q")
        self.assertEqual(rc, 0, err)
        lines = (self.dir / "t.csv").read_text().splitlines()
        (self.dir / "stretch.csv").write_text("\n".join([lines[0]] + lines[1 + 21750:1 + 22650]) + "\n")
        rc, out, err = run("reconstruct", self.dir / "stretch.csv", "--camera", self.dir / "t.camera.yaml", "-o",
                           self.dir / "j.csv", "--height", "1.75", "--threads", "1")
        self.assertEqual(rc, 0, err)
        summary = out.splitlines()[0]
        outliers = int(summary.split(" outliers")[0].rsplit(" ", 1)[1])
        self.assertLess(outliers, 20, summary)
        self.assertNotIn("iteration limit", out)
        pelvis_m = float(out.split("pelvis ")[1].split(" m")[0])
        # The walk's hip joints are 0.18 m apart (scripts/make-demo); the mirrored pose had 0.002.
        self.assertGreater(pelvis_m, 0.12, out)
        self.assertLess(pelvis_m, 0.24, out)
