"""Inside Blender: import a gaitlift clip, save a .blend, optionally render a frame.
blender -b --factory-startup --python-exit-code 1 --python import_clip.py -- CLIP OUT.blend SCALE [PNG] [FRAME]
"""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gaitlift_blender as gb  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:]
clip, out, scale = argv[0], argv[1], float(argv[2])
png = argv[3] if len(argv) > 3 and argv[3] else None
frame = int(argv[4]) if len(argv) > 4 and argv[4] else None
gb.clear_scene()
arm, first, count, fps = gb.import_clip(clip, bvh_scale=scale)
scene = bpy.context.scene
if png:
    gb.render_frame(png, frame if frame is not None else first + count // 2)
scene.frame_set(first)
bpy.ops.wm.save_as_mainfile(filepath=out)
print(f"blender-import: {clip}: armature '{arm.name}', {len(arm.pose.bones)} bones, frames {first}..{first + count - 1} "
      f"at {fps:.3f} fps -> {out}" + (f", rendered {png}" if png else ""))
