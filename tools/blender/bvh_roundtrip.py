"""Read an exported BVH back with Blender's importer: the independent half of the export check.

Imports EXPORTED.bvh (a file rigpose wrote) with Blender's BVH importer (settings and why in
bvh_blender.py) and writes every bone's world head (and the End Site tail of childless bones) at
every frame, as JSON in the same shape as bvh_positions.py. With --expected (JSON of the glTF
pose's world joint positions, as rigpose's export test writes it:
{"size": s, "frames": [{"frame": 0, "joints": {"name": [x, y, z]}}]}) it also prints the worst
head error over all joints and frames divided by the size, and exits 1 above --tolerance.

    python tools/blender/bvh_roundtrip.py EXPORTED.bvh [--expected EXPECTED.json]
        [--tolerance 1e-4] [-o OUT.json]
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bpy  # noqa: E402

from bvh_blender import IMPORT_SETTINGS, dump, frame_count, import_bvh, positions, script_args  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bvh")
    parser.add_argument("--expected", help="the glTF pose's joint positions to compare with")
    parser.add_argument("--tolerance", type=float, default=1e-4, help="worst error / size allowed")
    parser.add_argument("-o", "--output", help="write Blender's positions here")
    args = parser.parse_args(script_args())

    armature = import_bvh(os.path.abspath(args.bvh))
    n = frame_count(armature)
    frames = [{"frame": f, "joints": positions(armature, f)} for f in range(n)]
    dump(
        {
            "source": os.path.basename(args.bvh),
            "blender": bpy.app.version_string,
            "import": IMPORT_SETTINGS,
            "frame_count": n,
            "frames": frames,
        },
        args.output,
    )
    if not args.expected:
        return
    with open(args.expected, encoding="utf-8") as f:
        expected = json.load(f)
    size = expected["size"]
    worst, where, compared = 0.0, None, 0
    ours = {f["frame"]: f["joints"] for f in frames}
    for f in expected["frames"]:
        blender = ours.get(f["frame"])
        if blender is None:
            raise SystemExit(f"{args.bvh}: Blender has no frame {f['frame']}")
        for name, p in f["joints"].items():
            if name not in blender:
                raise SystemExit(f"{args.bvh}: Blender has no bone {name!r}")
            head = blender[name]["head"]
            d = sum((a - b) ** 2 for a, b in zip(head, p)) ** 0.5 / size
            compared += 1
            if d > worst:
                worst, where = d, (f["frame"], name)
    print(
        f"{args.bvh}: Blender vs expected: {compared} joint positions, worst {worst:.3e} x size"
        + (f" (frame {where[0]}, {where[1]})" if where else ""),
        file=sys.stderr,
    )
    if worst > args.tolerance:
        sys.exit(1)


if __name__ == "__main__":
    main()
