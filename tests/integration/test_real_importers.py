"""Files gaitlift writes, judged by the real importers: Blender 3.4 imports
them and reports bone positions; the Khronos glTF-Validator finds no error
or warning; assimp and three.js load them."""
import csv
import json
import math
import os
import pathlib
import re
import shlex
import shutil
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


def gltf_json(path):
    """The JSON of a .glb or .gltf."""
    data = open(path, "rb").read()
    if data[:4] == b"glTF":
        length = int.from_bytes(data[12:16], "little")
        return json.loads(data[20:20 + length])
    return json.loads(data)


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

    def test_rigs_land_the_ankle_where_the_subject_steps(self):
        # Retargeted onto RobotExpressive.glb (three.js's robot: IK feet, thigh shorter than shank) and onto a CMU
        # skeleton (a cgspeed BVH), read back by Blender from the written BVH: two-bone IK on the rig's own chain
        # puts the swinging ankle at the subject's step from the hip (as a fraction of the leg; planted feet are
        # held still and the pelvis sinks to reach them, so stance is left out), and every bent knee bends to the
        # side the subject's does.
        def sub(u, v):
            return [u[i] - v[i] for i in range(3)]

        def cross(u, v):
            return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]

        def dot(u, v):
            return sum(x * y for x, y in zip(u, v))

        def flexion(h, k, a):
            u, v = sub(k, h), sub(a, k)
            return math.degrees(math.acos(max(-1.0, min(1.0, dot(u, v) / math.hypot(*u) / math.hypot(*v)))))

        src = self.joints
        rigs = {"robot": (SHARED / "gltf" / "RobotExpressive.glb", ("UpperLegL", "LowerLegL", None),
                          ("UpperLegR", "LowerLegR", None)),
                "cmu": (MOCAP / "cmu_cgspeedmax_131_01.bvh", ("LeftHip", "LeftKnee", "LeftAnkle"),
                        ("RightHip", "RightKnee", "RightAnkle"))}
        for name, (rig, left, right) in rigs.items():
            out_bvh = self.dir / f"{name}.bvh"
            rc, _, err = run("retarget", self.dir / "joints.csv", "-o", out_bvh, "--skeleton", rig, "-q",
                             "--joints-out", self.dir / f"{name}_joints.csv")
            self.assertEqual(rc, 0, err)
            contact = [(r["contact_l"] == "1", r["contact_r"] == "1") for r in csv.DictReader(open(self.dir / f"{name}_joints.csv"))]
            swing = [[not any(c[s] for c in contact[max(0, i - 6):i + 7]) for i in range(len(contact))] for s in (0, 1)]
            dump = blender_dump(out_bvh, self.dir / f"{name}.json")
            b, tails = dump["bones"], dump["leaf_tails"]
            P = lambda row, side, j: [float(row[f"{side}{j}_{c}"]) for c in "xyz"]
            reach_error, wrong_bend, bent = [], 0, 0
            for s, (side, (hip, knee, ankle)) in enumerate((("L", left), ("R", right))):
                H = lambda i: b[hip][i]
                K = lambda i: b[knee][i]
                A = lambda i: b[ankle][i] if ankle else tails[knee][i]
                rig_leg = math.dist(H(0), K(0)) + math.dist(K(0), A(0))
                for i, row in enumerate(src):
                    h, k, a = P(row, side, "Hip"), P(row, side, "Knee"), P(row, side, "Ankle")
                    leg = math.dist(h, k) + math.dist(k, a)
                    if swing[s][i]:
                        reach_error.append(abs(math.dist(H(i), A(i)) / rig_leg - math.dist(h, a) / leg))
                    if flexion(h, k, a) < 15:
                        continue
                    bent += 1
                    hip_line = sub(P(row, "L", "Hip"), P(row, "R", "Hip"))
                    rig_line = sub(b[left[0]][i], b[right[0]][i])
                    if dot(cross(sub(k, h), sub(a, k)), hip_line) * dot(cross(sub(K(i), H(i)), sub(A(i), K(i))), rig_line) <= 0:
                        wrong_bend += 1
            self.assertGreater(len(reach_error), 40, f"{name}: too few swinging frames to judge")
            reach_error.sort()
            self.assertLess(reach_error[len(reach_error) // 2], 0.01, f"{name}: the ankle's reach differs (median)")
            self.assertLess(reach_error[int(0.9 * len(reach_error))], 0.05, f"{name}: the ankle's reach differs (p90)")
            self.assertGreater(bent, 50, f"{name}: too few bent knees to judge")
            self.assertEqual(wrong_bend, 0, f"{name}: {wrong_bend} of {bent} bent knees bend the other way")

    def check_rig_on_the_floor(self, report, name):
        """Blender's report of a rig playing 'gaitlift': the mesh's lowest vertex on the floor, and walking."""
        low = report["lowest"]
        z = sorted(p[2] for p in low)
        self.assertLess(abs(z[len(z) // 2]), 0.03, f"{name}: the lowest vertex is {z[len(z) // 2]:.3f} off the floor (median)")
        self.assertGreater(z[0], -0.03, f"{name}: the mesh goes {-z[0]:.3f} below the floor")
        travel = max(math.hypot(p[0] - low[0][0], p[1] - low[0][1]) for p in low)
        self.assertGreater(travel, 1.0, f"{name}: the lowest point travels only {travel:.2f}")

    def test_gltf_rigs_keep_everything_and_walk_on_the_floor(self):
        for rig in (SHARED / "gltf" / "CesiumMan.glb", SHARED / "gltf" / "RobotExpressive.glb"):
            out = self.dir / f"kept_{rig.stem}.glb"
            rc, _, err = run("retarget", self.dir / "joints.csv", "-o", out, "--skeleton", rig, "-q")
            self.assertEqual(rc, 0, err)
            before, after = gltf_json(rig), gltf_json(out)
            for key in ("meshes", "materials", "textures", "images", "skins", "samplers", "nodes"):
                self.assertEqual(len(after.get(key, [])), len(before.get(key, [])), f"{rig.name}: {key}")
            self.assertEqual([n.get("name") for n in after["nodes"]], [n.get("name") for n in before["nodes"]])
            self.assertEqual([a.get("name") for a in after["animations"]],
                             [a.get("name") for a in before["animations"]] + ["gaitlift"])
            extras = after["animations"][-1]["extras"]
            self.assertEqual(len(extras["contact_l"]), len(self.joints))
            self.assertGreater(sum(extras["contact_l"]), len(self.joints) // 4, "the left foot is never planted")
            p = subprocess.run([NODE, str(NODE_DIR / "validate_gltf.mjs"), "--like", str(rig), str(out)],
                               capture_output=True, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
            report = self.dir / f"kept_{rig.stem}.json"
            p = subprocess.run([str(SOURCE / "scripts" / "blender-import"), str(out), "-o", str(self.dir / "kept.blend"),
                                "--clip", "gaitlift", "--report", str(report)], capture_output=True, text=True,
                               timeout=600, env=blender_env())
            self.assertEqual(p.returncode, 0, p.stdout[-2000:] + p.stderr[-2000:])
            r = json.load(open(report))
            self.assertEqual(r["images"], len(before.get("images", [])), f"{rig.name}: Blender's images")
            self.assertGreaterEqual(r["meshes"], 1)
            self.assertIn("gaitlift", " ".join(r["actions"]))
            self.check_rig_on_the_floor(r, rig.name)

    def test_a_gltf_rig_with_image_files_comes_out_whole(self):
        # A .gltf rig whose buffer and texture are files beside it (the texture's name has a space, so its URI is
        # percent-encoded): the .glb written from it holds the texture's bytes unchanged.
        data = open(SHARED / "gltf" / "CesiumMan.glb", "rb").read()
        length = int.from_bytes(data[12:16], "little")
        doc = json.loads(data[20:20 + length])
        blob = data[20 + length + 8:]
        work = self.dir / "uri_rig"
        work.mkdir(exist_ok=True)
        view = doc["bufferViews"][doc["images"][0]["bufferView"]]
        mime = doc["images"][0]["mimeType"]  # CesiumMan's texture is a JPEG.
        png = blob[view.get("byteOffset", 0):view.get("byteOffset", 0) + view["byteLength"]]
        (work / "cesium skin.img").write_bytes(png)
        (work / "cesium.bin").write_bytes(blob[:doc["buffers"][0]["byteLength"]])
        doc["buffers"][0]["uri"] = "cesium.bin"
        doc["images"][0] = {"uri": "cesium%20skin.img"}  # No mimeType: it is told from the bytes.
        (work / "cesium.gltf").write_text(json.dumps(doc))
        out = work / "out.glb"
        rc, _, err = run("retarget", self.dir / "joints.csv", "-o", out, "--skeleton", work / "cesium.gltf", "-q")
        self.assertEqual(rc, 0, err)
        written = open(out, "rb").read()
        wlen = int.from_bytes(written[12:16], "little")
        wdoc = json.loads(written[20:20 + wlen])
        wblob = written[20 + wlen + 8:]
        image = wdoc["images"][0]
        self.assertNotIn("uri", image)
        self.assertEqual(image["mimeType"], mime)
        v = wdoc["bufferViews"][image["bufferView"]]
        self.assertEqual(wblob[v.get("byteOffset", 0):v.get("byteOffset", 0) + v["byteLength"]], png)
        p = subprocess.run([NODE, str(NODE_DIR / "validate_gltf.mjs"), "--like", str(SHARED / "gltf" / "CesiumMan.glb"),
                            str(out)], capture_output=True, text=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)

    def test_readme_rig_example(self):
        # The README's rig example, run as written (from a folder holding joints.csv, with the project's tests/
        # and scripts/ beside it): a textured character rendered mid-stride, its feet on the floor.
        readme = (SOURCE / "README.md").read_text()
        block = next(b for b in readme.split("```sh")[1:] if "tests/data/gltf/CesiumMan.glb" in b).split("```")[0]
        lines = [line for line in block.splitlines() if line.strip() and not line.startswith("#")]
        self.assertEqual(len(lines), 2, block)
        work = self.dir / "readme"
        work.mkdir(exist_ok=True)
        shutil.copy(self.dir / "joints.csv", work / "joints.csv")
        for name in ("tests", "scripts"):
            if not (work / name).exists():
                (work / name).symlink_to(SOURCE / name)
        for line in lines:
            argv = shlex.split(line)
            if argv[0] == "gaitlift":
                argv[0] = os.environ.get("GAITLIFT_BIN", "gaitlift")
            p = subprocess.run(argv, cwd=work, capture_output=True, text=True, timeout=600, env=blender_env())
            self.assertEqual(p.returncode, 0, line + "\n" + p.stdout[-2000:] + p.stderr[-2000:])
            if "blender-import" in line:
                rendered = re.search(r"\(frame (\d+)\)", p.stdout)
        self.assertIsNotNone(rendered, "blender-import does not say which frame it rendered")
        frame = int(rendered.group(1))
        report = json.load(open(work / "cesium.json"))
        self.check_rig_on_the_floor(report, "README example")
        # Mid-stride: the rendered frame's ankles are at least 70 % as far apart as they ever are.
        rows = list(csv.DictReader(open(work / "cesium_joints.csv")))
        gap = [math.dist([float(r[f"LAnkle_{c}"]) for c in "xz"], [float(r[f"RAnkle_{c}"]) for c in "xz"]) for r in rows]
        self.assertGreater(gap[frame - report["first"]], 0.7 * max(gap), "the render is not mid-stride")
        # The character shows, textured: the render has the texture's blue and green, not only greys.
        width, height, ch, px = read_png(work / "cesium.png")
        coloured = sum(1 for row in px for x in range(width)
                       if max(row[x * ch:x * ch + 3]) - min(row[x * ch:x * ch + 3]) > 60)
        self.assertGreater(coloured, 300, "the render shows no textured character")
        # And it is the whole figure in the frame, not a close-up of a part.
        # (Figure: brighter than the floor's grey, or coloured.)
        figure = [y for y, row in enumerate(px) for x in range(width)
                  if max(row[x * ch:x * ch + 3]) > 150 or max(row[x * ch:x * ch + 3]) - min(row[x * ch:x * ch + 3]) > 60]
        self.assertGreater(max(figure) - min(figure), height // 3, "the character is not a figure's height in the frame")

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
