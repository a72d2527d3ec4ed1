"""gaitlift diff: the cases of issue 5 on clips the project itself makes."""
import json
import re
import struct

from cli_support import MOCAP, CliTestCase, run


class Diff(CliTestCase):
    def setUp(self):
        super().setUp()
        d = self.dir
        rc, _, err = run("synth", MOCAP / "cmu_ccrig_002_01.bvh", "-o", d / "t.csv", "--truth", d / "j.csv", "-q")
        self.assertEqual(rc, 0, err)
        rc, _, err = run("retarget", d / "j.csv", "-o", d / "a.bvh", "-o", d / "a.glb", "-q")
        self.assertEqual(rc, 0, err)

    def edit_bvh(self, src, dst, frame, value_index, delta):
        lines = src.read_text().split("\n")
        start = next(i for i, l in enumerate(lines) if l.startswith("Frame Time")) + 1
        vals = lines[start + frame].split(" ")
        vals[value_index] = repr(float(vals[value_index]) + delta)
        lines[start + frame] = " ".join(vals)
        dst.write_text("\n".join(lines))

    def test_self_is_equal(self):
        for f in ("a.bvh", "a.glb"):
            rc, out, err = run("diff", self.dir / f, self.dir / f)
            self.assertEqual(rc, 0, out + err)
            self.assertTrue(out.startswith("equal"))

    def test_half_a_degree_at_one_frame_is_named(self):
        # Value 10 of a row: the 3rd rotation channel of the 3rd joint (Spine1 Yrotation under ZXY).
        self.edit_bvh(self.dir / "a.bvh", self.dir / "b.bvh", 37, 11, 0.5)
        rc, out, _ = run("diff", self.dir / "a.bvh", self.dir / "b.bvh")
        self.assertEqual(rc, 1, out)
        self.assertIn("1 of ", out)
        self.assertIn("first: frame 37, joint Spine1, Yrotation", out)
        rc, out, _ = run("diff", self.dir / "a.bvh", self.dir / "b.bvh", "--json")
        self.assertEqual(rc, 1)
        r = json.loads(out)
        self.assertEqual((r["first"]["frame"], r["first"]["joint"], r["first"]["channel"]), (37, "Spine1", "Yrotation"))
        self.assertEqual(r["keys_different"], 1)
        self.assertAlmostEqual(r["first"]["deviation"], 0.5, places=3)

    def test_a_tenth_of_a_microdegree_is_equal(self):
        self.edit_bvh(self.dir / "a.bvh", self.dir / "b.bvh", 37, 11, 1e-7)
        rc, out, _ = run("diff", self.dir / "a.bvh", self.dir / "b.bvh")
        self.assertEqual(rc, 0, out)

    def test_root_position_change_is_named(self):
        self.edit_bvh(self.dir / "a.bvh", self.dir / "b.bvh", 5, 1, 0.01)
        rc, out, _ = run("diff", self.dir / "a.bvh", self.dir / "b.bvh")
        self.assertEqual(rc, 1, out)
        self.assertIn("first: frame 5, joint Hips, Yposition", out)

    def test_flipped_quaternion_signs_are_equal(self):
        data = bytearray((self.dir / "a.glb").read_bytes())
        jlen = struct.unpack_from("<I", data, 12)[0]
        doc = json.loads(data[20:20 + jlen])
        bin0 = 20 + jlen + 8
        anim = doc["animations"][0]
        knee = next(i for i, n in enumerate(doc["nodes"]) if n.get("name") == "LeftLeg")
        ch = next(c for c in anim["channels"] if c["target"]["node"] == knee and c["target"]["path"] == "rotation")
        acc = doc["accessors"][anim["samplers"][ch["sampler"]]["output"]]
        view = doc["bufferViews"][acc["bufferView"]]
        off = bin0 + view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        for i in range(acc["count"] * 4):
            (v,) = struct.unpack_from("<f", data, off + 4 * i)
            struct.pack_into("<f", data, off + 4 * i, -v)
        (self.dir / "b.glb").write_bytes(bytes(data))
        self.assertNotEqual((self.dir / "a.glb").read_bytes(), (self.dir / "b.glb").read_bytes())
        rc, out, _ = run("diff", self.dir / "a.glb", self.dir / "b.glb")
        self.assertEqual(rc, 0, out)

    def test_another_rotation_order_with_the_same_rotations_is_equal(self):
        rc, _, err = run("retarget", self.dir / "j.csv", "-o", self.dir / "b.bvh", "--bvh-order", "XYZ", "-q")
        self.assertEqual(rc, 0, err)
        self.assertIn("Xrotation Yrotation Zrotation", (self.dir / "b.bvh").read_text())
        rc, out, _ = run("diff", self.dir / "a.bvh", self.dir / "b.bvh", "--json")
        self.assertEqual(rc, 0, out)
        r = json.loads(out)
        self.assertLess(r["max_world_deviation"], 1e-5)

    def test_other_names_or_frame_counts_differ_with_the_reason(self):
        rc, _, err = run("retarget", self.dir / "j.csv", "-o", self.dir / "cmu.bvh", "--skeleton", "cmu", "-q")
        self.assertEqual(rc, 0, err)
        rc, out, _ = run("diff", self.dir / "a.bvh", self.dir / "cmu.bvh")
        self.assertEqual(rc, 1, out)
        self.assertIn("is named 'Hips' vs 'root'", out)
        text = (self.dir / "a.bvh").read_text().rstrip("\n").split("\n")
        n = int(re.search(r"Frames: (\d+)", "\n".join(text)).group(1))
        short = "\n".join(text[:-1]).replace(f"Frames: {n}", f"Frames: {n - 1}") + "\n"
        (self.dir / "short.bvh").write_text(short)
        rc, out, _ = run("diff", self.dir / "a.bvh", self.dir / "short.bvh")
        self.assertEqual(rc, 1, out)
        self.assertIn(f"frame counts differ: {n} vs {n - 1}", out)

    def test_bad_inputs(self):
        self.assertBadInput(["diff", self.dir / "a.bvh", self.dir / "a.glb"], ["compare BVH with BVH"])
        bad = self.write("bad.bvh", "HIERARCHY\nROOT x\n{\n")
        self.assertBadInput(["diff", self.dir / "a.bvh", bad], ["bad.bvh", "line"])
        self.assertBadInput(["diff", self.dir / "a.glb", self.write("bad.glb", b"glTFjunk")], ["bad.glb"])


if __name__ == "__main__":
    import unittest
    unittest.main()
