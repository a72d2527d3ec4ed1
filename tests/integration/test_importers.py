"""Files gaitlift writes, judged by the real importers: Blender 3.4 imports
them and reports bone positions; the Khronos glTF-Validator finds no error
or warning; assimp and three.js load them."""
import csv
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import unittest

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "cli"))
sys.path.insert(0, str(HERE))
from cli_support import MOCAP, SHARED, run  # noqa: E402
import compare_blender  # noqa: E402
from png_read import read_png  # noqa: E402  (tests/support, on the path through cli_support)

SOURCE = pathlib.Path(os.environ.get("GAITLIFT_SOURCE_DIR", HERE.parent.parent))
BLENDER = os.environ.get("BLENDER", "blender")
NODE = os.environ.get("NODE", "node")
ASSIMP = os.environ.get("ASSIMP", "assimp")
NODE_DIR = HERE / "node"
SHARED_GLTF = SHARED / "gltf"


def blender_env():
    # Blender's embedded Python finds its standard library from the first
    # python3 on PATH; a pyenv or venv python there hides Debian's numpy.
    env = dict(os.environ)
    env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
    env.pop("PYTHONHOME", None)
    env.pop("PYTHONPATH", None)
    return env


def blender_dump(clip, out, scale=1.0):
    p = subprocess.run([BLENDER, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                        str(SOURCE / "scripts" / "blender" / "dump_bones.py"), "--", str(clip), str(out), str(scale)],
                       capture_output=True, text=True, timeout=600, env=blender_env())
    if p.returncode != 0:
        raise AssertionError(f"Blender failed on {clip}:\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    return json.load(open(out))


class Importers(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls._tmp = tempfile.TemporaryDirectory(prefix="gaitlift_integration_")
        cls.dir = pathlib.Path(cls._tmp.name)
        d = cls.dir
        rc, out, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "--camera", "paper", "-o", d / "tracks.csv",
                           "--truth", d / "truth.csv", "--noise-px", "1", "--seed", "4", "--keep-offscreen")
        assert rc == 0, err
        rc, out, err = run("convert", d / "tracks.csv", "--camera", d / "tracks.camera.yaml", "-o", d / "walk.bvh",
                           "-o", d / "walk.glb", "-o", d / "walk.gltf", "--joints-out", d / "joints.csv",
                           "--thigh", "0.4767", "--shank", "0.4982", "--arm-swing")
        assert rc == 0, err
        rc, out, err = run("retarget", d / "joints.csv", "-o", d / "walk_cm.bvh", "--bvh-units", "cm",
                           "--bvh-order", "XYZ", "--joints-out", d / "joints_cm.csv")
        assert rc == 0, err
        rc, out, err = run("retarget", d / "joints.csv", "-o", d / "walk_cmu.bvh", "-o", d / "walk_mixamorig.glb",
                           "--skeleton", "cmu")
        assert rc == 0, err
        rc, out, err = run("retarget", d / "joints.csv", "-o", d / "walk_rig.glb", "--skeleton", "mixamorig")
        assert rc == 0, err
        cls.joints = list(csv.DictReader(open(d / "joints.csv")))

    @classmethod
    def tearDownClass(cls):
        cls._tmp.cleanup()

    def check_blender_positions(self, clip, scale=1.0, prefix=""):
        dump = blender_dump(clip, self.dir / (pathlib.Path(clip).name + ".json"), scale)
        worst = compare_blender.compare(dump, self.joints, prefix)
        for joint, w in worst.items():
            self.assertLess(w, 1e-3, f"{clip}: {joint} is {w * 1000:.3f} mm from --joints-out")
        return dump

    def test_blender_bvh_matches_joints_out_within_1mm(self):
        dump = self.check_blender_positions(self.dir / "walk.bvh")
        self.check_avatar(dump)

    def test_blender_bvh_in_centimetres_with_another_order(self):
        self.check_blender_positions(self.dir / "walk_cm.bvh", scale=0.01)

    def test_blender_glb_and_gltf_match_joints_out_within_1mm(self):
        dump = self.check_blender_positions(self.dir / "walk.glb")
        self.check_avatar(dump)
        self.check_blender_positions(self.dir / "walk.gltf")
        self.check_blender_positions(self.dir / "walk_rig.glb", prefix="mixamorig:")

    def check_avatar(self, dump):
        """Upright, on the floor, facing the way it walks (Blender's Z-up world)."""
        b = dump["bones"]
        n = dump["frames"]
        for i in range(n):
            self.assertGreater(b["Head"][i][2], b["Hips"][i][2] + 0.3, f"frame {i}: head not above the hips")
        # The lowest point of the feet touches the floor in stance: the mannequin's
        # deformed mesh (glTF) or the toe tips, the End Sites (BVH).
        if dump["lowest_mesh_z"]:
            lows = dump["lowest_mesh_z"]
        else:
            t = dump["leaf_tails"]
            lows = [min(t["LeftToeBase"][i][2], t["RightToeBase"][i][2], b["LeftFoot"][i][2], b["RightFoot"][i][2])
                    for i in range(n)]
        lows = sorted(lows)
        self.assertLess(abs(lows[len(lows) // 20]), 0.02, f"lowest foot point {lows[len(lows) // 20]:.3f} m")
        self.assertGreater(lows[0], -0.05, "a foot sinks through the floor")
        # Forward (left x up) within 10 degrees of the walking direction, both
        # over one second: the pelvis itself turns a few degrees each step.
        worst = 0.0
        step = max(1, int(dump["fps"] * 0.5))

        def forward(i):
            lx = b["LeftUpLeg"][i][0] - b["RightUpLeg"][i][0]
            ly = b["LeftUpLeg"][i][1] - b["RightUpLeg"][i][1]
            return (ly, -lx)  # left x up: (lx, ly, 0) x (0, 0, 1) = (ly, -lx, 0)

        for i in range(step, n - step):
            fx = sum(forward(k)[0] for k in range(i - step, i + step + 1))
            fy = sum(forward(k)[1] for k in range(i - step, i + step + 1))
            walk = (b["Hips"][i + step][0] - b["Hips"][i - step][0], b["Hips"][i + step][1] - b["Hips"][i - step][1])
            if math.hypot(*walk) < 0.3:
                continue
            ang = math.degrees(math.atan2(fx * walk[1] - fy * walk[0], fx * walk[0] + fy * walk[1]))
            worst = max(worst, abs(ang))
        self.assertLess(worst, 10.0, f"forward axis up to {worst:.1f} deg from the walking direction")

    def test_rigs_keep_the_knee_flexion_within_2_degrees(self):
        # Retargeted onto RobotExpressive.glb (three.js's robot) and onto a CMU skeleton (a cgspeed BVH), the
        # knee angle that Blender reports from the written BVH follows the source's.
        def angle(h, k, a):
            u = [k[i] - h[i] for i in range(3)]
            v = [a[i] - k[i] for i in range(3)]
            c = sum(x * y for x, y in zip(u, v)) / math.hypot(*u) / math.hypot(*v)
            return math.degrees(math.acos(max(-1.0, min(1.0, c))))

        src = self.joints
        rigs = {"robot": (SHARED_GLTF / "RobotExpressive.glb", ("UpperLegL", "LowerLegL", None), ("UpperLegR", "LowerLegR", None)),
                "cmu": (MOCAP / "cmu_cgspeedmax_131_01.bvh", ("LeftHip", "LeftKnee", "LeftAnkle"),
                        ("RightHip", "RightKnee", "RightAnkle"))}
        for name, (rig, left, right) in rigs.items():
            out_bvh, out_glb = self.dir / f"{name}.bvh", self.dir / f"{name}.glb"
            rc, _, err = run("retarget", self.dir / "joints.csv", "-o", out_bvh, "-o", out_glb, "--skeleton", rig, "-q")
            self.assertEqual(rc, 0, err)
            p = subprocess.run([NODE, str(NODE_DIR / "validate_gltf.mjs"), str(out_glb)], capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stdout)
            dump = blender_dump(out_bvh, self.dir / f"{name}.json")
            b, tails = dump["bones"], dump["leaf_tails"]
            worst = 0.0
            for i, row in enumerate(src):
                for side, (hip, knee, ankle) in (("L", left), ("R", right)):
                    P = lambda j: [float(row[f"{side}{j}_{c}"]) for c in "xyz"]
                    ref = angle(P("Hip"), P("Knee"), P("Ankle"))
                    a = b[ankle][i] if ankle else tails[knee][i]
                    worst = max(worst, abs(angle(b[hip][i], b[knee][i], a) - ref))
            self.assertLess(worst, 2.0, f"{name}: knee flexion differs by up to {worst:.3f} deg")

    def test_gltf_validator_reports_no_errors_or_warnings(self):
        files = [self.dir / f for f in ("walk.glb", "walk.gltf", "walk_mixamorig.glb", "walk_rig.glb")]
        p = subprocess.run([NODE, str(NODE_DIR / "validate_gltf.mjs"), *map(str, files)], capture_output=True,
                           text=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        self.assertEqual(p.stdout.count("0 errors, 0 warnings"), len(files), p.stdout)

    def test_threejs_loads_every_file(self):
        files = [self.dir / f for f in ("walk.bvh", "walk_cm.bvh", "walk_cmu.bvh", "walk.glb", "walk.gltf")]
        p = subprocess.run([NODE, str(NODE_DIR / "load_three.mjs"), *map(str, files)], capture_output=True,
                           text=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        for line in p.stdout.splitlines():
            info = json.loads(line)
            self.assertNotIn("error", info)
            self.assertGreater(info["tracks"], 0)

    def test_assimp_opens_every_file(self):
        for f in ("walk.bvh", "walk_cm.bvh", "walk_cmu.bvh", "walk.glb", "walk.gltf"):
            p = subprocess.run([ASSIMP, "info", str(self.dir / f)], capture_output=True, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, f + ": " + p.stdout[-2000:] + p.stderr[-2000:])
            self.assertIn("Animations:", p.stdout)

    def test_a_rendered_bvh_shows_the_walker(self):
        # scripts/blender-import --render: a BVH is bones only, which do not render; the walker must show
        # as a figure of a person's height, not an empty floor.
        png, blend = self.dir / "walk.png", self.dir / "walk.blend"
        p = subprocess.run([str(SOURCE / "scripts" / "blender-import"), str(self.dir / "walk.bvh"), "-o", str(blend),
                            "--render", str(png)], capture_output=True, text=True, timeout=600, env=blender_env())
        self.assertEqual(p.returncode, 0, p.stdout[-2000:] + p.stderr[-2000:])
        width, height, ch, rows = read_png(png)
        figure = [(x, y) for y, row in enumerate(rows) for x in range(width)
                  if row[x * ch] > 120 and row[x * ch] > 2 * row[x * ch + 1] and row[x * ch] > 2 * row[x * ch + 2]]
        self.assertGreater(len(figure), 500, "the render shows no figure")
        ys = [y for _, y in figure]
        self.assertGreater(max(ys) - min(ys), height // 4, "the figure is not a person's height in the frame")

    def test_joints_out_is_the_reconstruction_to_within_a_millimetre(self):
        # The avatar is sized to the subject: its joints land on the reconstructed points.
        d = self.dir
        rc, _, err = run("reconstruct", d / "tracks.csv", "--camera", d / "tracks.camera.yaml", "-o", d / "rec.csv",
                         "--thigh", "0.4767", "--shank", "0.4982", "-q")
        self.assertEqual(rc, 0, err)
        rc, out, err = run("eval", d / "rec.csv", d / "joints.csv", "--json")
        self.assertEqual(rc, 0, err)
        self.assertLess(json.loads(out)["overall"]["mpjpe_mm"], 1.0)


if __name__ == "__main__":
    unittest.main()
