"""Blender-side helpers for gaitlift (run inside Blender 3.4+ with --python).

Imports a BVH or glTF/GLB made by gaitlift with the work-arounds Debian's
Blender 3.4 needs (see docs/formats.md and tests/integration):
- its BVH importer opens files with mode 'rU', which Python 3.11 rejects;
- its glTF importer uses numpy.bool, gone in NumPy 1.24;
and sets the scene's frame rate and range from the clip.
"""
import builtins
import json
import math
import os

import bpy


def _patch_bvh_open():
    import io_anim_bvh.import_bvh as import_bvh

    def open_without_u(path, mode="r", *args, **kwargs):
        return builtins.open(path, mode.replace("U", ""), *args, **kwargs)

    import_bvh.open = open_without_u


def _patch_numpy_bool():
    try:
        import numpy
        if not hasattr(numpy, "bool"):
            numpy.bool = bool
    except ImportError:
        pass


def clear_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)


def _set_fps(scene, fps):
    whole = max(1, int(round(fps)))
    scene.render.fps = whole
    scene.render.fps_base = whole / fps


def bvh_frame_time(path):
    with builtins.open(path) as f:
        for line in f:
            if line.strip().lower().startswith("frame time"):
                return float(line.split(":", 1)[1])
    raise ValueError(f"{path}: no Frame Time line")




def import_clip(path, bvh_scale=1.0, clip=None):
    """Imports the clip into the current scene; returns (armature, first_frame, frame_count, fps).
    clip: in a glTF with several animations (a rig's own and gaitlift's), the one to play: every armature's
    action of that name (Blender names them NAME or NAME_OBJECT) is made active."""
    scene = bpy.context.scene
    lower = path.lower()
    if lower.endswith(".bvh"):
        _patch_bvh_open()
        dt = bvh_frame_time(path)
        _set_fps(scene, 1.0 / dt)
        bpy.ops.import_anim.bvh(filepath=path, global_scale=bvh_scale, frame_start=1, use_fps_scale=False,
                                update_scene_fps=False, update_scene_duration=True, rotate_mode="NATIVE",
                                axis_forward="-Z", axis_up="Y")
    elif lower.endswith(".glb") or lower.endswith(".gltf"):
        _patch_numpy_bool()
        fps = _gltf_fps(path, clip)
        _set_fps(scene, fps)
        bpy.ops.import_scene.gltf(filepath=path)
        if clip:
            _play(clip, path)
    else:
        raise ValueError(f"{path}: expected .bvh, .glb or .gltf")
    arms = [o for o in scene.objects if o.type == "ARMATURE"]
    if not arms:
        raise RuntimeError(f"{path}: no armature was imported")
    arm = arms[0]
    action = arm.animation_data.action if arm.animation_data else None
    if action is None:
        raise RuntimeError(f"{path}: the armature has no action")
    start, end = action.frame_range
    first = int(round(start))
    count = int(round(end)) - first + 1
    scene.frame_start = first
    scene.frame_end = first + count - 1
    return arm, first, count, scene.render.fps / scene.render.fps_base


def _play(clip, path):
    """Makes the actions of animation `clip` the active ones (others stay stashed, muted, in the NLA)."""
    actions = [a for a in bpy.data.actions if a.name == clip or a.name.startswith(clip + "_")]
    if not actions:
        names = sorted(a.name for a in bpy.data.actions)
        raise RuntimeError(f"{path}: no animation '{clip}' (actions: {', '.join(names)})")
    for obj in bpy.context.scene.objects:
        if obj.animation_data is None:
            continue
        mine = [a for a in actions if a.name in (clip, f"{clip}_{obj.name}")]
        if mine or obj.type == "ARMATURE":
            obj.animation_data.action = mine[0] if mine else None
            for track in obj.animation_data.nla_tracks:
                track.mute = True


def _gltf_fps(path, clip=None):
    """Frame rate from the spacing of the first animation's key times (or those of animation `clip`)."""
    import struct
    with builtins.open(path, "rb") as f:
        data = f.read()
    if data[:4] == b"glTF":
        json_len = struct.unpack_from("<I", data, 12)[0]
        doc = json.loads(data[20:20 + json_len])
        bin_start = 20 + json_len + 8
        blob = data[bin_start:]
    else:
        doc = json.loads(data)
        uri = doc["buffers"][0]["uri"]
        with builtins.open(os.path.join(os.path.dirname(path), uri), "rb") as f:
            blob = f.read()
    anims = [a for a in doc["animations"] if clip is None or a.get("name") == clip] or doc["animations"]
    acc = doc["accessors"][anims[0]["samplers"][0]["input"]]
    view = doc["bufferViews"][acc["bufferView"]]
    off = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    n = acc["count"]
    times = struct.unpack_from(f"<{n}f", blob, off)
    if n < 2:
        return 30.0
    return (n - 1) / (times[-1] - times[0])


def bone_world_heads(arm, first, count, names=None):
    """{bone: [[x, y, z] per frame]} in Blender's world (Z up)."""
    scene = bpy.context.scene
    out = {}
    bones = [pb for pb in arm.pose.bones if names is None or pb.name in names]
    for pb in bones:
        out[pb.name] = []
    for i in range(count):
        scene.frame_set(first + i)
        for pb in bones:
            p = arm.matrix_world @ pb.head
            out[pb.name].append([p.x, p.y, p.z])
    return out


def bone_world_tails(arm, first, count, names):
    """{bone: [[x, y, z] per frame]} of the bones' tails (a leaf's tail is its End Site in a BVH import)."""
    scene = bpy.context.scene
    out = {n: [] for n in names if n in arm.pose.bones}
    for i in range(count):
        scene.frame_set(first + i)
        for n in out:
            p = arm.matrix_world @ arm.pose.bones[n].tail
            out[n].append([p.x, p.y, p.z])
    return out


def lowest_mesh_point(first, count, where=False):
    """Per frame, the lowest z of every deformed mesh vertex (None without meshes); with `where`, per frame
    the lowest vertex as [x, y, z]."""
    scene = bpy.context.scene
    meshes = [o for o in scene.objects if o.type == "MESH"]
    if not meshes:
        return None
    out = []
    for i in range(count):
        scene.frame_set(first + i)
        deps = bpy.context.evaluated_depsgraph_get()
        low = None
        for o in meshes:
            ev = o.evaluated_get(deps)
            me = ev.to_mesh()
            mw = ev.matrix_world
            for v in me.vertices:
                p = mw @ v.co
                if low is None or p.z < low[2]:
                    low = [p.x, p.y, p.z]
            ev.to_mesh_clear()
        out.append(low if where else low[2])
    return out


def widest_stride_frame(first, count, samples=120):
    """The frame (of up to `samples` spread over the clip) where the meshes reach furthest along the walk:
    mid-stride, feet apart. None without meshes."""
    scene = bpy.context.scene
    meshes = [o for o in scene.objects if o.type == "MESH"]
    arms = [o for o in scene.objects if o.type == "ARMATURE"]
    if not meshes or not arms:
        return None
    arm = arms[0]
    scene.frame_set(first)
    start = arm.matrix_world @ arm.pose.bones[0].head
    scene.frame_set(first + count - 1)
    travel = arm.matrix_world @ arm.pose.bones[0].head - start
    travel.z = 0.0
    if travel.length < 1e-6:
        return None
    travel.normalize()
    best, best_frame = -1.0, None
    step = max(1, count // samples)
    for frame in range(first, first + count, step):
        scene.frame_set(frame)
        deps = bpy.context.evaluated_depsgraph_get()
        along = []
        for o in meshes:
            ev = o.evaluated_get(deps)
            me = ev.to_mesh()
            mw = ev.matrix_world
            along += [(mw @ v.co).dot(travel) for v in me.vertices]
            ev.to_mesh_clear()
        if along and max(along) - min(along) > best:
            best, best_frame = max(along) - min(along), frame
    return best_frame


def _is_skinned_by(obj, arm):
    return obj.type == "MESH" and any(m.type == "ARMATURE" and m.object == arm for m in obj.modifiers)


def add_stick_figure(arm):
    """A BVH is bones only, and bones do not render: gives each bone a thin
    double pyramid from its head to its tail, skinned to it (one vertex group
    per bone, an Armature modifier), so a render shows the pose. Does nothing
    when a mesh is already skinned to the armature (a glTF avatar)."""
    from mathutils import Vector
    if any(_is_skinned_by(o, arm) for o in bpy.context.scene.objects):
        return None
    verts, faces, groups = [], [], []
    for bone in arm.data.bones:
        head, tail = bone.head_local, bone.tail_local
        axis = tail - head
        if axis.length < 1e-6:
            continue
        q = axis.to_track_quat("Z", "Y")
        x, y = q @ Vector((1, 0, 0)), q @ Vector((0, 1, 0))
        r = max(0.008, 0.07 * axis.length)
        waist = head + 0.2 * axis
        base = len(verts)
        verts += [waist + (x * dx + y * dy) * r for dx, dy in ((1, 0), (0, 1), (-1, 0), (0, -1))] + [head, tail]
        for i in range(4):
            j = (i + 1) % 4
            faces += [(base + 4, base + j, base + i), (base + 5, base + i, base + j)]
        groups.append((bone.name, list(range(base, base + 6))))
    mesh = bpy.data.meshes.new("gaitlift_sticks")
    mesh.from_pydata([tuple(v) for v in verts], [], faces)
    obj = bpy.data.objects.new("gaitlift_sticks", mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.matrix_world = arm.matrix_world.copy()
    for name, indices in groups:
        obj.vertex_groups.new(name=name).add(indices, 1.0, "REPLACE")
    obj.modifiers.new("Armature", "ARMATURE").object = arm
    material = bpy.data.materials.new("gaitlift_sticks")
    material.diffuse_color = (0.85, 0.12, 0.05, 1.0)  # What the Workbench render draws.
    mesh.materials.append(material)
    return obj


def render_frame(path_png, frame, resolution=(640, 480)):
    """Renders one frame with a camera that looks at the armature from the
    side; a bare armature (a BVH) is drawn as a stick figure."""
    from mathutils import Vector
    scene = bpy.context.scene
    arm = [o for o in scene.objects if o.type == "ARMATURE"][0]
    add_stick_figure(arm)
    # Side on to the walk: the camera looks across the root's travel over the clip.
    scene.frame_set(scene.frame_start)
    start = arm.matrix_world @ arm.pose.bones[0].head
    scene.frame_set(scene.frame_end)
    travel = arm.matrix_world @ arm.pose.bones[0].head - start
    travel.z = 0.0
    side = Vector((-travel.y, travel.x, 0.0)).normalized() if travel.length > 0.2 else Vector((1.0, 0.0, 0.0))
    scene.frame_set(frame)
    hips = arm.matrix_world @ arm.pose.bones[0].head
    # Framing: the figure's meshes at this frame (a rig may be any size), else a person's height.
    deps = bpy.context.evaluated_depsgraph_get()
    points = []
    for o in scene.objects:
        if o.type == "MESH":
            ev = o.evaluated_get(deps)
            points += [ev.matrix_world @ Vector(c) for c in ev.bound_box]
    centre, height = Vector((hips.x, hips.y, 1.0)), 2.0
    if points:
        lo = Vector([min(p[i] for p in points) for i in range(3)])
        hi = Vector([max(p[i] for p in points) for i in range(3)])
        centre, height = 0.5 * (lo + hi), max(hi.z - lo.z, 0.2)
    cam_data = bpy.data.cameras.new("gaitlift_camera")
    cam = bpy.data.objects.new("gaitlift_camera", cam_data)
    scene.collection.objects.link(cam)
    distance = 2.7 * height  # The figure fills about 70 % of the frame's height (50 mm lens, 4:3).
    cam.location = (centre.x + distance * side.x, centre.y + distance * side.y, centre.z)
    direction = centre - cam.location
    direction.z = 0.0
    cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    light_data = bpy.data.lights.new("gaitlift_sun", type="SUN")
    light = bpy.data.objects.new("gaitlift_sun", light_data)
    light.rotation_euler = (math.radians(50), 0, math.radians(30))
    scene.collection.objects.link(light)
    bpy.ops.mesh.primitive_plane_add(size=20 * max(1.0, height / 2.0), location=(centre.x, centre.y, 0))
    scene.render.engine = "BLENDER_WORKBENCH"
    if bpy.data.images:
        scene.display.shading.color_type = "TEXTURE"  # The character's own textures, as a viewer shows them.
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.filepath = path_png
    bpy.ops.render.render(write_still=True)
