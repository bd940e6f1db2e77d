#!/usr/bin/env python3
"""Writes wide skeletons for timing fan-out costs: a root joint with N children spread on a
circle around it (in the xy plane, radius 1, root 1 above the ground), as a BVH take (one
frame of zeros) and as a glTF with one skin and no mesh.

    python3 tools/perf/make-wide.py N OUT_DIR [--depth D] [--names A,B,...]

writes OUT_DIR/wideN.bvh and OUT_DIR/wideN.gltf. With --depth D every child starts a chain of
D joints going outwards (default 1: the children are leaves). With --names, the joints at each
level of the chains are all called by that level's name (say `LeftUpLeg,LeftLeg`: a fan of
named limb candidates) and the files are called wideN-names. Then, e.g.:

    rigpose render OUT_DIR/wide30000.bvh -o x.png      # the skeleton overlay
    rigpose pose samples/humanoid.glb --from OUT_DIR/wide30000.bvh -o x.glb
    rigpose inspect OUT_DIR/wide30000.gltf --humanoid
"""

import argparse
import json
import math
import os


def spokes(n, depth, names):
    """(name, parent index or None, offset from parent) of every joint, parents first."""
    joints = [("root", None, (0.0, 1.0, 0.0))]
    for i in range(n):
        a = 2 * math.pi * i / n
        d = (round(math.cos(a), 6), round(math.sin(a), 6), 0.0)
        parent = 0
        for k in range(depth):
            name = names[k] if k < len(names) else f"j{i}_{k}"
            joints.append((name, parent, d))
            parent = len(joints) - 1
    return joints


def bvh(joints):
    children = [[] for _ in joints]
    for j, (_, p, _) in enumerate(joints):
        if p is not None:
            children[p].append(j)
    out = ["HIERARCHY"]
    values = 0
    # Iterative writer: (joint, 0) opens it, (joint, 1) closes it.
    stack = [(0, 0)]
    while stack:
        j, closing = stack.pop()
        if closing:
            out.append("}")
            continue
        name, p, (x, y, z) = joints[j]
        out.append(f"{'ROOT' if p is None else 'JOINT'} {name}")
        out.append("{")
        out.append(f"OFFSET {x} {y} {z}")
        out.append("CHANNELS 3 Zrotation Xrotation Yrotation")
        values += 3
        if not children[j]:
            out.append("End Site")
            out.append("{")
            out.append(f"OFFSET {x} {y} {z}")
            out.append("}")
        stack.append((j, 1))
        for c in reversed(children[j]):
            stack.append((c, 0))
    out += ["MOTION", "Frames: 1", "Frame Time: 0.033333", " ".join(["0"] * values)]
    return "\n".join(out) + "\n"


def gltf(joints):
    nodes = [{"name": name, "translation": list(t)} for name, _, t in joints]
    for j, (_, p, _) in enumerate(joints):
        if p is not None:
            nodes[p].setdefault("children", []).append(j)
    return {
        "asset": {"version": "2.0", "generator": "tools/perf/make-wide.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "skins": [{"joints": list(range(len(joints)))}],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int)
    ap.add_argument("out_dir")
    ap.add_argument("--depth", type=int, default=1)
    ap.add_argument("--names", default="")
    a = ap.parse_args()
    os.makedirs(a.out_dir, exist_ok=True)
    names = [x for x in a.names.split(",") if x]
    joints = spokes(a.n, a.depth, names)
    stem = f"wide{a.n}" + (f"x{a.depth}" if a.depth != 1 else "") + ("-names" if names else "")
    stem = os.path.join(a.out_dir, stem)
    with open(stem + ".bvh", "w") as f:
        f.write(bvh(joints))
    with open(stem + ".gltf", "w") as f:
        json.dump(gltf(joints), f, separators=(",", ":"))
    print(stem + ".bvh", stem + ".gltf")


if __name__ == "__main__":
    main()
