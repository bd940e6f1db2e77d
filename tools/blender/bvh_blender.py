"""Shared code of the Blender BVH scripts: import a BVH with Blender's own importer, in the
file's own axes, units and frame numbering, and read back every bone's posed head (and tail for
childless bones, which is the End Site).

Import settings, and why they make Blender's positions comparable with rigpose's FK:
- axis_forward='Y', axis_up='Z': the importer's axis conversion from (Y forward, Z up) to
  Blender's (Y forward, Z up) is the identity, so positions stay in the file's own axes (the
  default, -Z forward and Y up, would rotate a Y-up file into Blender's Z-up world).
- global_scale=1: positions stay in the file's units.
- frame_start=1, use_fps_scale=False: the importer keys file frame k (0-based) at Blender frame
  1 + k, whatever the frame time, so frame k is read at scene frame 1 + k.
- rotate_mode='NATIVE': each bone keeps the file's Euler order (the default); positions do not
  depend on it, but it keeps the keyed values closest to the file's.
- update_scene_fps=False, update_scene_duration=False: the scene is not touched; frame_set
  evaluates the keys directly, and keys sit on whole frames, so no interpolation happens.
- target='ARMATURE': one bone per joint; pose-bone heads in armature space, mapped through the
  armature object's world matrix (the identity here), are the joints' world positions.

Blender builds bones in float32, so its positions carry about 1e-7 relative error.
"""

import json
import sys

import bpy

IMPORT_SETTINGS = {
    "axis_forward": "Y",
    "axis_up": "Z",
    "global_scale": 1.0,
    "frame_start": 1,
    "use_fps_scale": False,
    "rotate_mode": "NATIVE",
    "update_scene_fps": False,
    "update_scene_duration": False,
    "target": "ARMATURE",
}


def import_bvh(path):
    """Imports `path` into an empty scene; returns the armature object."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    result = bpy.ops.import_anim.bvh(filepath=path, **IMPORT_SETTINGS)
    if result != {"FINISHED"}:
        raise SystemExit(f"{path}: Blender's BVH importer failed: {result}")
    armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    if len(armatures) != 1:
        raise SystemExit(f"{path}: expected one armature, found {len(armatures)}")
    return armatures[0]


def frame_count(armature):
    """How many file frames the armature's action holds (keys at 1 .. N)."""
    action = armature.animation_data.action if armature.animation_data else None
    if action is None or not action.fcurves:
        return 0
    return max(len(c.keyframe_points) for c in action.fcurves)


def positions(armature, frame, digits=6):
    """World head of every bone (tail too for childless bones) at file frame `frame` (0-based)."""
    bpy.context.scene.frame_set(1 + frame)
    world = armature.matrix_world
    out = {}
    for bone in armature.pose.bones:
        entry = {"head": [round(v, digits) for v in world @ bone.head]}
        if not bone.children:
            entry["tail"] = [round(v, digits) for v in world @ bone.tail]
        out[bone.name] = entry
    return out


def dump(data, out_path):
    """Writes `data` as compact, deterministic JSON to `out_path` (or stdout for None)."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":")) + "\n"
    if out_path:
        with open(out_path, "w", encoding="utf-8") as f:
            f.write(text)
    else:
        sys.stdout.write(text)


def script_args():
    """The arguments after `--` when run inside blender, else after the script name."""
    argv = sys.argv
    return argv[argv.index("--") + 1:] if "--" in argv else argv[1:]
