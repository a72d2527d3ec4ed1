"""Inside Blender: import a gaitlift clip, save a .blend, optionally render a frame.
blender -b --factory-startup --python-exit-code 1 --python import_clip.py -- CLIP OUT.blend SCALE [PNG] [FRAME] [NAME] [REPORT]
NAME: the animation to play (a rig's glTF holds several). REPORT: a JSON file of what Blender sees: per frame the
lowest mesh vertex (x, y, z; Z up), and the counts of meshes, materials, images and actions.
"""
import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gaitlift_blender as gb  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:]
clip, out, scale = argv[0], argv[1], float(argv[2])
png = argv[3] if len(argv) > 3 and argv[3] else None
frame = int(argv[4]) if len(argv) > 4 and argv[4] else None
name = argv[5] if len(argv) > 5 and argv[5] else None
report = argv[6] if len(argv) > 6 and argv[6] else None
gb.clear_scene()
arm, first, count, fps = gb.import_clip(clip, bvh_scale=scale, clip=name)
scene = bpy.context.scene
if report:
    with open(report, "w") as f:
        json.dump({"first": first, "count": count, "fps": fps, "armatures": sum(o.type == "ARMATURE" for o in scene.objects),
                   "meshes": sum(o.type == "MESH" for o in scene.objects), "materials": len(bpy.data.materials),
                   "images": len(bpy.data.images), "actions": sorted(a.name for a in bpy.data.actions),
                   "lowest": gb.lowest_mesh_point(first, count, where=True)}, f)
if png:
    if frame is None:  # Mid-stride where the clip has a mesh, else the middle of the clip.
        frame = gb.widest_stride_frame(first, count)
    gb.render_frame(png, frame if frame is not None else first + count // 2)
scene.frame_set(first)
bpy.ops.wm.save_as_mainfile(filepath=out)
print(f"blender-import: {clip}: armature '{arm.name}', {len(arm.pose.bones)} bones, frames {first}..{first + count - 1} "
      f"at {fps:.3f} fps -> {out}" + (f", rendered {png} (frame {frame if frame is not None else first + count // 2})" if png else ""))
