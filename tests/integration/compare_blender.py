"""Compares bone world positions that Blender reports (dump_bones.py JSON)
with a gaitlift joints CSV: Blender's world is Z-up, (x, y, z)_gaitlift =
(x, z, -y)_blender. Prints the largest difference per joint; exits 1 when
any exceeds the tolerance.
Usage: compare_blender.py DUMP.json JOINTS.csv [TOL_M] [PREFIX]
"""
import csv
import json
import sys

BONES = {"LHip": "LeftUpLeg", "LKnee": "LeftLeg", "LAnkle": "LeftFoot", "LToe": "LeftToeBase",
         "RHip": "RightUpLeg", "RKnee": "RightLeg", "RAnkle": "RightFoot", "RToe": "RightToeBase"}


def load(dump_path, joints_path, prefix=""):
    dump = json.load(open(dump_path))
    rows = list(csv.DictReader(open(joints_path)))
    return dump, rows


def compare(dump, rows, prefix=""):
    bones = dump["bones"]
    if dump["frames"] != len(rows):
        raise SystemExit(f"frame counts differ: Blender {dump['frames']}, joints {len(rows)}")
    worst = {}
    for joint, bone in BONES.items():
        b = bones.get(prefix + bone)
        if b is None:
            raise SystemExit(f"bone {prefix + bone} not in the Blender dump")
        w = 0.0
        for i, row in enumerate(rows):
            ours = (float(row[joint + "_x"]), float(row[joint + "_y"]), float(row[joint + "_z"]))
            bx, by, bz = b[i]
            theirs = (bx, bz, -by)
            w = max(w, max(abs(a - c) for a, c in zip(ours, theirs)))
        worst[joint] = w
    return worst


if __name__ == "__main__":
    tol = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-3
    prefix = sys.argv[4] if len(sys.argv) > 4 else ""
    dump, rows = load(sys.argv[1], sys.argv[2])
    worst = compare(dump, rows, prefix)
    for j, w in worst.items():
        print(f"{j}: {w * 1000:.4f} mm")
    sys.exit(0 if max(worst.values()) <= tol else 1)
