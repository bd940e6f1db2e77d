"""Blender's joint positions for a BVH file, as JSON: an independent reference for rigpose's FK.

Imports FILE.bvh with Blender's BVH importer (settings and why in bvh_blender.py) and prints
every bone's world head, and the tail (End Site) of childless bones, at the chosen file frames
(0-based, as rigpose numbers them), in the file's own units and axes:

    {"source": "01_01.bvh", "blender": "4.2.0", "import": {...}, "frames": [
        {"frame": 0, "joints": {"Hips": {"head": [x, y, z]}, "LeftToeBase": {"head": [...],
         "tail": [...]}, ...}}, ...]}

Usage (bpy as a Python module, or blender --background --python SCRIPT -- ARGS):

    python tools/blender/bvh_positions.py FILE.bvh [--every N] [--frames 0,7,42] [-o OUT.json]

--every N takes frames 0, N, 2N, ... plus the last frame; --frames lists them; without either,
every frame.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bpy  # noqa: E402

from bvh_blender import IMPORT_SETTINGS, dump, frame_count, import_bvh, positions, script_args  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bvh")
    parser.add_argument("--every", type=int, help="every N-th frame, plus the last")
    parser.add_argument("--frames", help="comma-separated 0-based frames")
    parser.add_argument("-o", "--output", help="write JSON here instead of stdout")
    args = parser.parse_args(script_args())

    armature = import_bvh(os.path.abspath(args.bvh))
    n = frame_count(armature)
    if args.frames:
        frames = [int(f) for f in args.frames.split(",")]
    elif args.every:
        frames = sorted(set(range(0, n, args.every)) | ({n - 1} if n else set()))
    else:
        frames = list(range(n))
    bad = [f for f in frames if not 0 <= f < max(n, 1)]
    if bad:
        raise SystemExit(f"{args.bvh}: frames {bad} do not exist (the file has {n})")
    dump(
        {
            "source": os.path.basename(args.bvh),
            "blender": bpy.app.version_string,
            "import": IMPORT_SETTINGS,
            "frame_count": n,
            "frames": [{"frame": f, "joints": positions(armature, f)} for f in frames],
        },
        args.output,
    )


if __name__ == "__main__":
    main()
