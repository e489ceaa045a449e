# Imports a BVH or glTF file into an empty Blender scene and writes, as JSON, the world position
# of every bone's head (and of every other object with a parent: the markers) at the asked frames
# of the file (frame 0 is the file's first: Blender's frame 1 for BVH, 0 for glTF keys at 0 s),
# with the scene's rate and the imported actions' frame range.
# Usage: blender -b --factory-startup --python blender_pose.py -- FILE FPS FRAME[,FRAME...] OUT.json
#        [BVH_METRES_PER_UNIT]
import builtins
import json
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
path, fps, frames, out = args[0], float(args[1]), [int(f) for f in args[2].split(",")], args[3]
bvh_scale = float(args[4]) if len(args) > 4 else 1.0

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
# glTF keys are seconds: the scene's rate decides the frames they land on.
scene.render.fps = max(1, round(fps))
scene.render.fps_base = scene.render.fps / fps

is_bvh = path.lower().endswith(".bvh")
if is_bvh:
    # Blender 3.4's BVH importer opens files with mode 'rU', which Python 3.11 rejects.
    real_open = builtins.open

    def open_without_u(file, mode="r", *rest, **named):
        return real_open(file, mode.replace("U", ""), *rest, **named)

    builtins.open = open_without_u
    try:
        bpy.ops.import_anim.bvh(
            filepath=path, global_scale=bvh_scale, update_scene_fps=False,
            update_scene_duration=True,
        )
    finally:
        builtins.open = real_open
else:
    # Blender 3.4's glTF importer builds meshes with `np.bool`, which numpy 1.24 (Debian 12's)
    # removed.
    import numpy

    if not hasattr(numpy, "bool"):
        numpy.bool = bool
    bpy.ops.import_scene.gltf(filepath=path)

actions = [a for a in bpy.data.actions]
start = min(a.frame_range[0] for a in actions)
end = max(a.frame_range[1] for a in actions)
armatures = [o for o in scene.objects if o.type == "ARMATURE"]
report = {
    "fps": scene.render.fps / scene.render.fps_base,
    "frame_start": start,
    "frame_end": end,
    "armatures": len(armatures),
    "objects": [o.name for o in scene.objects],
    "frames": {},
}
for k in frames:
    scene.frame_set((1 if is_bvh else 0) + k)
    bpy.context.view_layer.update()
    points = {}
    for arm in armatures:
        for bone in arm.pose.bones:
            points[bone.name] = list(arm.matrix_world @ bone.head)
    for o in scene.objects:
        if o.type != "ARMATURE" and o.parent is not None and o.parent.type != "ARMATURE":
            points.setdefault(o.name, list(o.matrix_world.translation))
    report["frames"][str(k)] = points
with open(out, "w") as f:
    json.dump(report, f)
