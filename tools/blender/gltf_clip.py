"""Play a glTF clip with Blender's glTF importer: the independent half of the retarget check.

Imports MODEL.glb with Blender's own glTF importer (io_import_scene_gltf2, as shipped with the
bpy module), selects the action the importer built from the animation named CLIP, and prints
every bone's world head at each time, converted back to glTF axes (Blender is Z-up: glTF
(x, y, z) is Blender (x, -z, y)). The importer keys a time t at frame t·fps (scene fps 24);
times between frames are evaluated as subframes. With --expected (a JSON list, one
`rigpose inspect MODEL --animation CLIP --time T --json` report per time) it prints the worst
joint error over all times divided by the report's size, and exits 1 above --tolerance.

    python tools/blender/gltf_clip.py MODEL.glb CLIP T1,T2,... [--expected E.json]
        [--tolerance 1e-4] [-o OUT.json]
"""

import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bpy  # noqa: E402

from bvh_blender import script_args  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("model")
    parser.add_argument("clip")
    parser.add_argument("times")
    parser.add_argument("--expected")
    parser.add_argument("--tolerance", type=float, default=1e-4)
    parser.add_argument("-o", "--output")
    args = parser.parse_args(script_args())
    times = [float(t) for t in args.times.split(",")]

    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=os.path.abspath(args.model))
    armature = next(o for o in bpy.data.objects if o.type == "ARMATURE")
    actions = [a for a in bpy.data.actions if a.name == f"{args.clip}_{armature.name}"]
    if not actions:
        sys.exit(f"{args.model}: Blender imported no action for clip {args.clip!r}")
    armature.animation_data.action = actions[0]
    scene = bpy.context.scene
    fps = scene.render.fps / scene.render.fps_base
    frames = []
    for t in times:
        f = t * fps
        scene.frame_set(int(math.floor(f)), subframe=f - math.floor(f))
        joints = {}
        for bone in armature.pose.bones:
            x, y, z = armature.matrix_world @ bone.head
            joints[bone.name] = [x, z, -y]
        frames.append({"time": t, "joints": joints})
    out = {"blender": bpy.app.version_string, "clip": args.clip, "frames": frames}
    if args.output:
        with open(args.output, "w") as f:
            json.dump(out, f)
    if args.expected:
        with open(args.expected) as f:
            expected = json.load(f)
        worst, where, size = 0.0, None, expected[0]["size"]
        for frame, report in zip(frames, expected):
            for j in report["skins"][0]["joints"]:
                got = frame["joints"].get(j["name"])
                if got is None:
                    continue
                d = math.dist(got, j["world_position"])
                if d > worst:
                    worst, where = d, (frame["time"], j["name"])
        print(f"Blender {bpy.app.version_string} vs rigpose, clip {args.clip!r} at {len(times)} "
              f"times: worst {worst / size:.2e} x size at {where}")
        sys.exit(0 if worst / size <= args.tolerance else 1)


main()
