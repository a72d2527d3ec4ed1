"""Reliability through the executable: a convert killed mid-write leaves the
previous outputs intact and no temporary behind; identical inputs give
identical bytes, with any thread count."""
import os
import signal
import subprocess
import time

from cli_support import BIN, MOCAP, CliTestCase, run


class Reliability(CliTestCase):
    def setUp(self):
        super().setUp()
        rc, _, err = run("synth", MOCAP / "sfu_nus_0005_Walking001.bvh", "-o", self.dir / "t.csv", "--noise-px", "1", "-q")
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
