#!/usr/bin/env python3
"""Writes small BVH takes derived from the CMU take tests/fixtures/bvh/01_01.bvh, on skeletons
that differ from CMU's in the ways takes from other tools do: joint names, units, rest pose,
facing and rotation order. They carry the CMU actor's motion, so retargeting them is retargeting
real mocap, and they are small (200 frames).

How a take is derived. CMU's rest (every channel zero) has identity joint rotations, so its rest
offsets are world vectors. For each kept CMU joint j (world rotation W_j at a frame) the new
skeleton has a joint whose rest offsets are CMU's turned by a rest turn P_j (the arms lowered
from CMU's T to the new rest), turned into the new world by G (a facing) and scaled by s (the
units). Giving the new joint the world rotation N_j = G W_j P_j^-1 G^-1 puts every child where
CMU's is: N_j (s G P_j o) = s G (W_j o). So the local rotation written is
N_parent^-1 N_j = G P_parent W_parent^-1 W_j P_j^-1 G^-1, exactly (up to the 4 decimals written).
Only joints whose rotation is always zero in 01_01 (LHipJoint, RHipJoint) are left out, and the
finger leaves; so every kept bone moves rigidly with its CMU bone, and the new take's bone
directions are CMU's turned by G (checked below, by reading the written file back).

Standard library only. Deterministic: `--check` compares the files on disk with what this script
would write and exits 1 on any difference.

    python3 tools/bvh/derive_takes.py            # (re)write the takes
    python3 tools/bvh/derive_takes.py --check    # exit 1 unless the committed files are current
"""

import argparse
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
FIXTURES = os.path.join(HERE, "..", "..", "tests", "fixtures", "bvh")
SOURCE = "01_01.bvh"

# CMU's units are 1/0.45 inches: 0.056444 m (the CMU database's documented scale).
CMU_METRES = 0.056444

# ---------------------------------------------------------------------------------------------
# 3x3 matrices as tuples of rows.


def mat_mul(a, b):
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def mat_vec(a, v):
    return tuple(sum(a[i][k] * v[k] for k in range(3)) for i in range(3))


def transpose(a):
    return tuple(tuple(a[j][i] for j in range(3)) for i in range(3))


IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def axis_rotation(axis, degrees):
    """The rotation by `degrees` about world axis 0 (X), 1 (Y) or 2 (Z), right-handed."""
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    if axis == 0:
        return ((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c))
    if axis == 1:
        return ((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))


AXES = {"X": 0, "Y": 1, "Z": 2}


def euler_matrix(order, angles):
    """BVH channels: R = R_first · R_second · R_third (the order the channels are listed)."""
    m = IDENTITY
    for axis, a in zip(order, angles):
        m = mat_mul(m, axis_rotation(AXES[axis], a))
    return m


def euler_angles(order, m):
    """Angles (degrees) of R = R_i(a) R_j(b) R_k(c) for the axis order `order` (three distinct)."""
    i, j, k = (AXES[c] for c in order)
    even = (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1))
    e = 1.0 if even else -1.0
    b = math.asin(max(-1.0, min(1.0, e * m[i][k])))
    a = math.atan2(-e * m[j][k], m[k][k])
    c = math.atan2(-e * m[i][j], m[i][i])
    out = tuple(math.degrees(x) for x in (a, b, c))
    back = euler_matrix(order, out)
    assert max(abs(back[r][q] - m[r][q]) for r in range(3) for q in range(3)) < 1e-9, (order, out)
    return out


# ---------------------------------------------------------------------------------------------
# Reading BVH (the subset CMU and this script write).


class Joint:
    def __init__(self, name, parent):
        self.name = name
        self.parent = parent
        self.offset = (0.0, 0.0, 0.0)
        self.channels = []
        self.end = None  # End Site offset


def read_bvh(path):
    with open(path) as f:
        words = f.read().split()
    joints, stack, pos = [], [], 0
    current = None
    while words[pos] != "MOTION":
        w = words[pos]
        if w in ("ROOT", "JOINT"):
            current = Joint(words[pos + 1], stack[-1] if stack else None)
            joints.append(current)
            pos += 2
        elif w == "End":
            pos += 2  # End Site
            assert words[pos] == "{" and words[pos + 1] == "OFFSET"
            joints[stack[-1]].end = tuple(float(x) for x in words[pos + 2 : pos + 5])
            pos += 6  # { OFFSET x y z }
            continue
        elif w == "{":
            stack.append(len(joints) - 1)
            pos += 1
        elif w == "}":
            stack.pop()
            pos += 1
        elif w == "OFFSET":
            current.offset = tuple(float(x) for x in words[pos + 1 : pos + 4])
            pos += 4
        elif w == "CHANNELS":
            n = int(words[pos + 1])
            current.channels = words[pos + 2 : pos + 2 + n]
            pos += 2 + n
        else:
            pos += 1
    assert words[pos + 1] == "Frames:" and words[pos + 3] == "Frame" and words[pos + 4] == "Time:"
    frames, frame_time = int(words[pos + 2]), float(words[pos + 5])
    values = [float(x) for x in words[pos + 6 :]]
    width = sum(len(j.channels) for j in joints)
    assert len(values) == frames * width, (len(values), frames, width)
    motion = [values[f * width : (f + 1) * width] for f in range(frames)]
    return joints, motion, frame_time


def world(joints, row):
    """World rotations and positions of every joint for one motion row."""
    rot, pos, k = [], [], 0
    for j in joints:
        t = list(j.offset)
        angles, order = [], ""
        for c in j.channels:
            v = row[k]
            k += 1
            if c.endswith("position"):
                t[AXES[c[0]]] += v
            else:
                angles.append(v)
                order += c[0]
        local = euler_matrix(order, angles) if order else IDENTITY
        if j.parent is None:
            rot.append(local)
            pos.append(tuple(t))
        else:
            pr = rot[j.parent]
            rot.append(mat_mul(pr, local))
            pos.append(tuple(a + b for a, b in zip(pos[j.parent], mat_vec(pr, t))))
    return rot, pos


# ---------------------------------------------------------------------------------------------
# The derived takes.

LEFT_DOWN = axis_rotation(2, -90.0)  # CMU's left arm, along +X, turned to -Y
RIGHT_DOWN = axis_rotation(2, 90.0)  # its right arm, along -X, turned to -Y


def a_pose(side, down, forward):
    """Arms lowered `down` degrees from the T (about the front axis) and swung `forward` degrees
    towards the front (+Z), for `side` 'L' (+X) or 'R' (-X)."""
    sign = 1.0 if side == "L" else -1.0
    lower = axis_rotation(2, -sign * down)
    swing = axis_rotation(1, -sign * forward)
    return mat_mul(swing, lower)


# Each take: CMU joint → new name (in CMU's hierarchy order; a joint not listed is left out and
# its children hang from its parent), the rest turns, the facing G, the scale, the rotation
# order, and which CMU frames to keep.
TAKES = [
    {
        "file": "cmu_01_01_biped_cm.bvh",
        "what": "3ds Max Biped names (Bip01_L_Thigh), centimetres, arms-down rest, ZXY channels",
        "names": {
            "Hips": "Bip01_Pelvis",
            "LeftUpLeg": "Bip01_L_Thigh",
            "LeftLeg": "Bip01_L_Calf",
            "LeftFoot": "Bip01_L_Foot",
            "LeftToeBase": "Bip01_L_Toe0",
            "RightUpLeg": "Bip01_R_Thigh",
            "RightLeg": "Bip01_R_Calf",
            "RightFoot": "Bip01_R_Foot",
            "RightToeBase": "Bip01_R_Toe0",
            "LowerBack": "Bip01_Spine",
            "Spine": "Bip01_Spine1",
            "Spine1": "Bip01_Spine2",
            "Neck": "Bip01_Neck",
            "Neck1": "Bip01_Neck1",
            "Head": "Bip01_Head",
            "LeftShoulder": "Bip01_L_Clavicle",
            "LeftArm": "Bip01_L_UpperArm",
            "LeftForeArm": "Bip01_L_Forearm",
            "LeftHand": "Bip01_L_Hand",
            "RightShoulder": "Bip01_R_Clavicle",
            "RightArm": "Bip01_R_UpperArm",
            "RightForeArm": "Bip01_R_Forearm",
            "RightHand": "Bip01_R_Hand",
        },
        "turns": {
            "LeftArm": LEFT_DOWN,
            "LeftForeArm": LEFT_DOWN,
            "LeftHand": LEFT_DOWN,
            "RightArm": RIGHT_DOWN,
            "RightForeArm": RIGHT_DOWN,
            "RightHand": RIGHT_DOWN,
        },
        "facing": IDENTITY,
        "scale": 100.0 * CMU_METRES,
        "order": "ZXY",
        "frames": range(0, 1200, 6),
    },
    {
        "file": "cmu_01_01_unreal_m.bvh",
        "what": "Unreal names (thigh_l, spine_01), metres, A-pose rest (arms 45 degrees down and "
        "20 degrees forward), facing -Z, XYZ channels",
        "names": {
            "Hips": "pelvis",
            "LeftUpLeg": "thigh_l",
            "LeftLeg": "calf_l",
            "LeftFoot": "foot_l",
            "LeftToeBase": "ball_l",
            "RightUpLeg": "thigh_r",
            "RightLeg": "calf_r",
            "RightFoot": "foot_r",
            "RightToeBase": "ball_r",
            "LowerBack": "spine_01",
            "Spine": "spine_02",
            "Spine1": "spine_03",
            "Neck": "neck_01",
            "Neck1": "neck_02",
            "Head": "head",
            "LeftShoulder": "clavicle_l",
            "LeftArm": "upperarm_l",
            "LeftForeArm": "lowerarm_l",
            "LeftHand": "hand_l",
            "RightShoulder": "clavicle_r",
            "RightArm": "upperarm_r",
            "RightForeArm": "lowerarm_r",
            "RightHand": "hand_r",
        },
        "turns": {
            **{j: a_pose("L", 45.0, 20.0) for j in ("LeftArm", "LeftForeArm", "LeftHand")},
            **{j: a_pose("R", 45.0, 20.0) for j in ("RightArm", "RightForeArm", "RightHand")},
        },
        "facing": axis_rotation(1, 180.0),
        "scale": CMU_METRES,
        "order": "XYZ",
        "frames": range(0, 1600, 8),
    },
]

# 01_01's humanoid bones (VRM 1.0 names): what a reader of the takes needs to know of them,
# written with the derived takes' into TRUTH, together with each take's rest axes.
CMU_HUMANOID = {
    "hips": "Hips",
    "spine": "LowerBack",
    "chest": "Spine",
    "upperChest": "Spine1",
    "neck": "Neck",
    "head": "Head",
    "leftUpperLeg": "LeftUpLeg",
    "leftLowerLeg": "LeftLeg",
    "leftFoot": "LeftFoot",
    "leftToes": "LeftToeBase",
    "rightUpperLeg": "RightUpLeg",
    "rightLowerLeg": "RightLeg",
    "rightFoot": "RightFoot",
    "rightToes": "RightToeBase",
    "leftShoulder": "LeftShoulder",
    "leftUpperArm": "LeftArm",
    "leftLowerArm": "LeftForeArm",
    "leftHand": "LeftHand",
    "rightShoulder": "RightShoulder",
    "rightUpperArm": "RightArm",
    "rightLowerArm": "RightForeArm",
    "rightHand": "RightHand",
    "leftThumbMetacarpal": "LThumb",
    "rightThumbMetacarpal": "RThumb",
}
TRUTH = "takes.truth.json"


def axis_name(v):
    k = max(range(3), key=lambda i: abs(v[i]))
    assert abs(abs(v[k]) - 1.0) < 1e-9, v
    return ("+" if v[k] > 0 else "-") + "XYZ"[k]


def truth(joints):
    """Each take's humanoid map and rest axes (left, up, front), 01_01's first."""
    rest = world(joints, [0.0] * sum(len(j.channels) for j in joints))[1]
    at = {j.name: p for j, p in zip(joints, rest)}
    left = [a - b for a, b in zip(at["LeftUpLeg"], at["RightUpLeg"])]
    up = [a - b for a, b in zip(at["Head"], at["Hips"])]
    # 01_01 rests facing +Z with its left on +X, Y up.
    assert left[0] > 0.99 * math.hypot(*left) and up[1] > 0.99 * math.hypot(*up)
    out = {SOURCE: {"humanoid": CMU_HUMANOID, "left": "+X", "up": "+Y", "front": "+Z"}}
    for take in TAKES:
        humanoid = {b: take["names"][j] for b, j in CMU_HUMANOID.items() if j in take["names"]}
        g = take["facing"]
        axes = {k: axis_name(mat_vec(g, v)) for k, v in (("left", (1, 0, 0)), ("up", (0, 1, 0)), ("front", (0, 0, 1)))}
        out[take["file"]] = {"humanoid": humanoid, **axes, "from": SOURCE, "frames": [take["frames"][0], take["frames"][-1], take["frames"].step]}
    return json.dumps(out, indent=1) + "\n"


# Joints 01_01 never rotates, that a take may leave out (their children keep moving rigidly).
STILL = {"LHipJoint", "RHipJoint"}


def fmt(v, decimals=4):
    """Angles to 1e-4 degrees; lengths (`decimals` 6) to 1e-6 units (a micrometre in metres)."""
    s = f"{v:.{decimals}f}"
    return s[1:] if s.startswith("-") and float(s) == 0.0 else s


def derive(take, joints, motion, frame_time):
    names, turns, g, scale, order = take["names"], take["turns"], take["facing"], take["scale"], take["order"]
    gt = transpose(g)
    index = {j.name: i for i, j in enumerate(joints)}
    kept = [i for i, j in enumerate(joints) if j.name in names]
    # A left-out joint either never rotates (its kept children move rigidly with its parent)
    # or carries no kept joint (the fingers).
    def kept_below(i):
        return any(c.parent == i and (c.name in names or kept_below(k)) for k, c in enumerate(joints))

    for i, j in enumerate(joints):
        assert j.name in names or j.name in STILL or not kept_below(i), j.name

    def kept_parent(i):
        p = joints[i].parent
        while p is not None and joints[p].name not in names:
            assert joints[p].name in STILL, joints[p].name
            p = joints[p].parent
        return p

    turn = lambda i: turns.get(joints[i].name, IDENTITY)
    rest_rot, rest_pos = world(joints, [0.0] * len(motion[0]))
    assert all(r == IDENTITY for r in rest_rot)
    # Rest offsets in the new world: the CMU rest vector from the kept parent, turned by the
    # parent's rest turn, the facing and the scale.
    lines = ["HIERARCHY"]
    children = {i: [c for c in kept if kept_parent(c) == i] for i in kept}

    def new_vec(i, v):
        return tuple(scale * x for x in mat_vec(g, mat_vec(turn(i), v)))

    def write(i, depth):
        pad = "\t" * depth
        j = joints[i]
        p = kept_parent(i)
        kind = "ROOT" if p is None else "JOINT"
        offset = (0.0, 0.0, 0.0) if p is None else new_vec(p, tuple(a - b for a, b in zip(rest_pos[i], rest_pos[p])))
        lines.append(f"{pad}{kind} {names[j.name]}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}\tOFFSET {' '.join(fmt(x, 6) for x in offset)}")
        rot = " ".join(f"{a}rotation" for a in order)
        if p is None:
            lines.append(f"{pad}\tCHANNELS 6 Xposition Yposition Zposition {rot}")
        else:
            lines.append(f"{pad}\tCHANNELS 3 {rot}")
        if children[i]:
            for c in children[i]:
                write(c, depth + 1)
        else:
            # The End Site: CMU's, or the left-out leaf child's offset.
            end = j.end
            if end is None:
                # The first descendant away from the joint (a hand's finger tip).
                d = i
                while end is None:
                    d = next(c for c, x in enumerate(joints) if x.parent == d)
                    v = tuple(a - b for a, b in zip(rest_pos[d], rest_pos[i]))
                    if sum(x * x for x in v) > 0.0:
                        end = v
            lines.append(f"{pad}\tEnd Site")
            lines.append(f"{pad}\t{{")
            lines.append(f"{pad}\t\tOFFSET {' '.join(fmt(x, 6) for x in new_vec(i, end))}")
            lines.append(f"{pad}\t}}")
        lines.append(f"{pad}}}")

    root = kept[0]
    assert joints[root].parent is None
    write(root, 0)
    # Channel order is the hierarchy's, depth first, as written.
    written = []

    def walk(i):
        written.append(i)
        for c in children[i]:
            walk(c)

    walk(root)
    frames = list(take["frames"])
    step = frames[1] - frames[0]
    lines.append("MOTION")
    lines.append(f"Frames: {len(frames)}")
    # 01_01 says 0.008333: 120 fps.
    lines.append(f"Frame Time: {step / round(1.0 / frame_time):.7f}")
    for f in frames:
        rot, pos = world(joints, motion[f])
        new_world = {i: mat_mul(mat_mul(g, mat_mul(rot[i], transpose(turn(i)))), gt) for i in written}
        row = []
        for i in written:
            p = kept_parent(i)
            if p is None:
                row.extend(fmt(scale * x, 6) for x in mat_vec(g, pos[i]))
                local = new_world[i]
            else:
                local = mat_mul(transpose(new_world[p]), new_world[i])
            row.extend(fmt(a) for a in euler_angles(order, local))
        lines.append(" ".join(row))
    return "\n".join(lines) + "\n", [(index_of, names[joints[index_of].name]) for index_of in written]


def worst_direction(take, text_path, joints, motion):
    """The worst angle (degrees) between a bone of the written take (read back) and CMU's,
    turned by the facing, over every written frame."""
    new_joints, new_motion, _ = read_bvh(text_path)
    names = take["names"]
    by_new = {v: k for k, v in names.items()}
    cmu_index = {j.name: i for i, j in enumerate(joints)}
    worst = 0.0
    for row, f in zip(new_motion, take["frames"]):
        _, npos = world(new_joints, row)
        _, cpos = world(joints, motion[f])
        for i, j in enumerate(new_joints):
            if j.parent is None:
                continue
            a = tuple(x - y for x, y in zip(npos[i], npos[j.parent]))
            c, p = cmu_index[by_new[j.name]], cmu_index[by_new[new_joints[j.parent].name]]
            b = mat_vec(take["facing"], tuple(x - y for x, y in zip(cpos[c], cpos[p])))
            na, nb = math.sqrt(sum(x * x for x in a)), math.sqrt(sum(x * x for x in b))
            if na < 1e-6 * take["scale"] or nb < 1e-6:
                continue
            cos = sum(x * y for x, y in zip(a, b)) / (na * nb)
            worst = max(worst, math.degrees(math.acos(max(-1.0, min(1.0, cos)))))
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="compare with the files on disk; exit 1 on any difference")
    args = ap.parse_args()
    joints, motion, frame_time = read_bvh(os.path.join(FIXTURES, SOURCE))
    stale = []
    files = [(TRUTH, truth(joints))]
    for take in TAKES:
        files.append((take["file"], derive(take, joints, motion, frame_time)[0]))
    for name, text in files:
        path = os.path.join(FIXTURES, name)
        if args.check:
            with open(path) as f:
                if f.read() != text:
                    stale.append(path)
            continue
        with open(path, "w", newline="\n") as f:
            f.write(text)
        take = next((t for t in TAKES if t["file"] == name), None)
        if take is None:
            print(f"{name}: the takes' humanoid maps and rest axes")
            continue
        worst = worst_direction(take, path, joints, motion)
        print(f"{take['file']}: {take['what']}; {len(take['frames'])} frames; worst bone direction "
              f"against 01_01's, read back: {worst:.4f} degrees")
        assert worst < 0.01, worst
    if stale:
        for p in stale:
            print(f"derive_takes.py --check: {os.path.normpath(p)} differs", file=sys.stderr)
        print("derive_takes.py --check: run python3 tools/bvh/derive_takes.py and commit the result", file=sys.stderr)
        sys.exit(1)
    if args.check:
        print(f"derive_takes.py --check: {len(files)} files are up to date")


if __name__ == "__main__":
    main()
