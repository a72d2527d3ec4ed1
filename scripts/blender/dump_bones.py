"""Inside Blender: import a clip and write every bone's world head position per frame as JSON.
blender -b --factory-startup --python-exit-code 1 --python scripts/blender/dump_bones.py -- CLIP OUT.json [BVH_SCALE]
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gaitlift_blender as gb  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:]
clip, out = argv[0], argv[1]
scale = float(argv[2]) if len(argv) > 2 else 1.0
gb.clear_scene()
arm, first, count, fps = gb.import_clip(os.path.abspath(clip), bvh_scale=scale)
heads = gb.bone_world_heads(arm, first, count)
leaves = [pb.name for pb in arm.pose.bones if not pb.children]
tails = gb.bone_world_tails(arm, first, count, leaves)
lowest = gb.lowest_mesh_point(first, count)
with open(out, "w") as f:
    json.dump({"clip": clip, "first_frame": first, "frames": count, "fps": fps, "bones": heads, "leaf_tails": tails,
               "lowest_mesh_z": lowest}, f)
print(f"dump_bones: {clip}: {len(heads)} bones, {count} frames from {first} at {fps:.3f} fps -> {out}")
