#!/usr/bin/env python3
"""Writes a synthetic skinned GLB for timing `rigpose diff-rig`: 60 joints (a root and six
chains) and 50 032 vertices (a tube around every bone, weights blended between a bone's two
joints).

    python3 tools/perf/make-rig.py OUT.glb [--weights-changed]

With --weights-changed, the vertices of one bone hand a tenth of their weight to the root, so a
diff of the two files has weights and posed displacement to report.
"""

import json
import math
import struct
import sys
from array import array

CHAINS = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0.6, 0.6, 0.5)]
LINKS = [10, 10, 10, 10, 10, 9]  # 59 joints below the root
RINGS, SIDES, STEP, RADIUS = 53, 16, 0.1, 0.02


def main():
    out = sys.argv[1]
    changed = "--weights-changed" in sys.argv[2:]
    nodes = [{"name": "root", "children": []}]
    world = [(0.0, 0.0, 0.0)]
    bones = []  # (parent joint, child joint)
    for c, (d, n) in enumerate(zip(CHAINS, LINKS)):
        length = math.sqrt(sum(x * x for x in d))
        d = tuple(x / length for x in d)
        parent = 0
        for k in range(n):
            j = len(nodes)
            nodes.append({"name": f"chain{c}_{k}", "translation": [x * STEP for x in d]})
            nodes[parent].setdefault("children", []).append(j)
            world.append(tuple(world[parent][i] + d[i] * STEP for i in range(3)))
            bones.append((parent, j, d))
            parent = j
    joints = len(nodes)
    pos, jnt, wgt, idx = array("f"), array("B"), array("f"), array("I")
    for b, (p, j, d) in enumerate(bones):
        # Two unit vectors across the bone.
        a = (0.0, 0.0, 1.0) if abs(d[2]) < 0.9 else (1.0, 0.0, 0.0)
        u = (d[1] * a[2] - d[2] * a[1], d[2] * a[0] - d[0] * a[2], d[0] * a[1] - d[1] * a[0])
        lu = math.sqrt(sum(x * x for x in u))
        u = tuple(x / lu for x in u)
        v = (d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2], d[0] * u[1] - d[1] * u[0])
        base = len(pos) // 3
        for r in range(RINGS):
            t = r / (RINGS - 1)
            for s in range(SIDES):
                ang = 2 * math.pi * s / SIDES
                for i in range(3):
                    pos.append(world[p][i] + d[i] * STEP * t
                               + RADIUS * (math.cos(ang) * u[i] + math.sin(ang) * v[i]))
                w = [1.0 - t, t]
                if changed and b == 12:
                    w = [w[0] * 0.9, w[1] * 0.9]
                    jnt.extend([p, j, 0, 0])
                    wgt.extend([w[0], w[1], 0.1, 0.0])
                else:
                    jnt.extend([p, j, 0, 0])
                    wgt.extend([w[0], w[1], 0.0, 0.0])
        for r in range(RINGS - 1):
            for s in range(SIDES):
                a0 = base + r * SIDES + s
                a1 = base + r * SIDES + (s + 1) % SIDES
                idx.extend([a0, a0 + SIDES, a1, a1, a0 + SIDES, a1 + SIDES])
    ibm = array("f")
    for (x, y, z) in world:
        ibm.extend([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -x, -y, -z, 1])
    count = len(pos) // 3
    blobs = [pos.tobytes(), jnt.tobytes(), wgt.tobytes(), idx.tobytes(), ibm.tobytes()]
    views, offset = [], 0
    for blob in blobs:
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob)})
        offset += len(blob)
    lo = [min(pos[i::3]) for i in range(3)]
    hi = [max(pos[i::3]) for i in range(3)]
    nodes.append({"name": "body", "mesh": 0, "skin": 0})
    doc = {
        "asset": {"version": "2.0", "generator": "rigpose tools/perf/make-rig.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, joints]}],
        "nodes": nodes,
        "skins": [{"joints": list(range(joints)), "inverseBindMatrices": 4, "skeleton": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1,
                                                   "WEIGHTS_0": 2}, "indices": 3}]}],
        "buffers": [{"byteLength": offset}],
        "bufferViews": views,
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": count, "type": "VEC3",
             "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5121, "count": count, "type": "VEC4"},
            {"bufferView": 2, "componentType": 5126, "count": count, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5125, "count": len(idx), "type": "SCALAR"},
            {"bufferView": 4, "componentType": 5126, "count": joints, "type": "MAT4"},
        ],
    }
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    bin_ = b"".join(blobs)
    bin_ += b"\0" * (-len(bin_) % 4)
    total = 12 + 8 + len(js) + 8 + len(bin_)
    with open(out, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, total))
        f.write(struct.pack("<I4s", len(js), b"JSON") + js)
        f.write(struct.pack("<I4s", len(bin_), b"BIN\0") + bin_)
    print(f"{out}: {joints} joints, {count} vertices")


if __name__ == "__main__":
    main()
