#!/usr/bin/env python3
"""Writes tests/fixtures/corpus: low-poly skinned humanoids in the layouts real exporters write.

Each rig is built from a body whose landmarks are placed in a canonical frame (metres, floor at 0,
facing +Z, the character's left on +X), then
  - posed at rest (T-pose, A-pose at 45 degrees, arms down),
  - turned to face its exporter's front and moved to its origin,
  - given its exporter's joint orientations (no rotation, bone along Y, bone along X),
  - put under its exporter's root nodes (a -90 degree X rotation for Z-up tools, a 0.01 scale
    for centimetres) and written as TRS or as matrices.
Local transforms are derived from those world frames, written with 8 significant digits, and the
ground truth (NAME.truth.json) is forward kinematics of the numbers as written, in double
precision here: independent of rigpose. The skinned mesh is a box around each deforming bone,
bound at rest (inverse bind matrices are the inverse world matrices of the rest pose), with
one to four influences per vertex.

Standard library only. Deterministic: the same bytes on every run (`--check` compares the
files on disk with what this script would write and exits 1 on any difference).

    python3 tools/corpus/make.py            # (re)write tests/fixtures/corpus
    python3 tools/corpus/make.py --check    # exit 1 unless the committed files are up to date
"""

import argparse
import json
import math
import os
import struct
import sys

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "fixtures", "corpus")

# ---------------------------------------------------------------------------------------------
# Small linear algebra: vectors are 3-tuples, 3x3 matrices tuples of rows, 4x4 lists of rows.


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def length(a):
    return math.sqrt(dot(a, a))


def unit(a):
    n = length(a)
    return (a[0] / n, a[1] / n, a[2] / n)


def lerp(a, b, t):
    return add(a, mul(sub(b, a), t))


I3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def m3_mul(a, b):
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def m3_vec(m, v):
    return tuple(m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2] for i in range(3))


def m3_cols(x, y, z):
    return ((x[0], y[0], z[0]), (x[1], y[1], z[1]), (x[2], y[2], z[2]))


def m3_scale(m, s):
    return tuple(tuple(v * s for v in row) for row in m)


def rot(axis, degrees):
    """Rotation about `axis` by `degrees` (right-handed); multiples of 90 degrees are exact."""
    x, y, z = unit(axis)
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    if degrees % 90 == 0:
        c, s = round(c), round(s)
    t = 1 - c
    return (
        (t * x * x + c, t * x * y - s * z, t * x * z + s * y),
        (t * x * y + s * z, t * y * y + c, t * y * z - s * x),
        (t * x * z - s * y, t * y * z + s * x, t * z * z + c),
    )


def m4(lin, t):
    return [list(lin[0]) + [t[0]], list(lin[1]) + [t[1]], list(lin[2]) + [t[2]], [0.0, 0.0, 0.0, 1.0]]


def m4_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def m4_lin(m):
    return tuple(tuple(m[i][:3]) for i in range(3))


def m4_t(m):
    return (m[0][3], m[1][3], m[2][3])


def m3_inv(m):
    (a, b, c), (d, e, f), (g, h, i) = m
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    return (
        ((e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det),
        ((f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det),
        ((d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det),
    )


def m4_inv(m):
    li = m3_inv(m4_lin(m))
    return m4(li, mul(m3_vec(li, m4_t(m)), -1.0))


def quat_from_m3(m):
    """Unit quaternion (x, y, z, w) of a rotation matrix, with w >= 0."""
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = ((m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, 0.25 * s)
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2
        q = (0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s)
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2
        q = ((m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s)
    else:
        s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2
        q = ((m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s, (m[1][0] - m[0][1]) / s)
    n = math.sqrt(sum(v * v for v in q))
    q = tuple(v / n for v in q)
    return tuple(-v for v in q) if q[3] < 0 else q


def m3_from_quat(q):
    x, y, z, w = q
    return (
        (1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def num(x, digits=8):
    """A float as written to JSON: `digits` significant digits, tiny values and -0 as 0."""
    if abs(x) < 1e-12:
        return 0.0
    v = float(f"{x:.{digits}g}")
    return 0.0 if v == 0 else v


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


# ---------------------------------------------------------------------------------------------
# The body: canonical landmarks (metres, floor 0, facing +Z, left +X).


class Body:
    """Landmarks of a standing humanoid of height `H` with proportions `p`."""

    def __init__(self, H, head=0.13, leg=0.49, shoulder=0.115, hip=0.055, upper=0.172, fore=0.152,
                 hand=0.108, neck=0.045, foot=0.15, girth=1.0):
        self.H = H
        self.head_frac = head
        self.girth = girth
        y_thigh = leg * H
        self.y_hips = y_thigh + 0.035 * H
        self.y_head = H * (1 - 0.9 * head)
        self.y_neck = self.y_head - neck * H
        self.y_shoulder = self.y_neck - 0.03 * H
        f = H
        self.p = {}
        for side, sx in (("L", 1.0), ("R", -1.0)):
            P = lambda x, y, z: (sx * x, y, z)
            self.p["thigh" + side] = P(hip * f, y_thigh, 0.0)
            self.p["knee" + side] = P(hip * f * 0.95, y_thigh * 0.535, 0.006 * f)
            self.p["ankle" + side] = P(hip * f * 0.9, 0.045 * f, -0.018 * f)
            self.p["ball" + side] = P(hip * f * 0.95, 0.012 * f, -0.018 * f + 0.7 * foot * f)
            self.p["toe" + side] = P(hip * f * 0.95, 0.012 * f, -0.018 * f + foot * f)
            ys = self.y_shoulder
            self.p["clav" + side] = P(0.018 * f, ys + 0.012 * f, 0.012 * f)
            sh = P(shoulder * f, ys, -0.006 * f)
            self.p["shoulder" + side] = sh
            self.p["elbow" + side] = add(sh, P(upper * f, 0.0, -0.01 * f))
            self.p["wrist" + side] = add(self.p["elbow" + side], P(fore * f, 0.0, 0.008 * f))
            w = self.p["wrist" + side]
            self.p["handend" + side] = add(w, P(hand * f, 0.0, 0.0))
            # Fingers along +X (palm down), spread along Z; the thumb forward and down.
            palm = 0.45 * hand * f
            phal = (0.55 * hand * f) * 0.45, (0.55 * hand * f) * 0.30, (0.55 * hand * f) * 0.25
            for k, (finger, z, scale) in enumerate(
                (("index", 0.016, 0.95), ("middle", 0.005, 1.0), ("ring", -0.006, 0.95), ("little", -0.016, 0.8))
            ):
                base = add(w, P(palm * (1.0 if k < 3 else 0.92), 0.0, z * f))
                self.p[finger + "0" + side] = add(w, P(0.012 * f, 0.0, z * f * 0.6))
                pts = [base]
                for seg in phal:
                    pts.append(add(pts[-1], P(seg * scale, -0.0015 * f, 0.0)))
                for i, q in enumerate(pts):
                    self.p[f"{finger}{i + 1}{side}"] = q
            d = unit((0.55, -0.35, 0.75))
            t0 = add(w, P(0.01 * f, -0.006 * f, 0.012 * f))
            pts = [t0]
            for seg in (0.03 * f, 0.024 * f, 0.02 * f):
                pts.append(add(pts[-1], P(d[0] * seg, d[1] * seg, d[2] * seg)))
            for i, q in enumerate(pts):
                self.p[f"thumb{i + 1}{side}"] = q
            hh = head * f
            self.p["eye" + side] = P(0.22 * hh, self.y_head + 0.42 * hh, 0.30 * hh)
        hh = head * f
        self.p["hips"] = (0.0, self.y_hips, 0.0)
        self.p["neck"] = (0.0, self.y_neck, -0.004 * f)
        self.p["head"] = (0.0, self.y_head, 0.0)
        self.p["headtop"] = (0.0, H, 0.0)
        self.p["jaw"] = (0.0, self.y_head + 0.10 * hh, 0.10 * hh)
        self.p["chin"] = (0.0, self.y_head - 0.02 * hh, 0.42 * hh)
        self.p["floor"] = (0.0, 0.0, 0.0)

    def spine(self, n, y0=None, y1=None):
        """`n` points from just above the hips to below the neck, the back slightly curved."""
        H = self.H
        y0 = self.y_hips + 0.045 * H if y0 is None else y0
        y1 = self.y_neck - 0.09 * H if y1 is None else y1
        pts = []
        for i in range(n):
            t = i / (n - 1) if n > 1 else 0.0
            pts.append((0.0, y0 + (y1 - y0) * t, -0.012 * H * math.sin(math.pi * t) + 0.004 * H * t))
        return pts

    def neck_chain(self, n):
        return [lerp(self.p["neck"], self.p["head"], i / n) for i in range(n)]


# ---------------------------------------------------------------------------------------------
# A rig design: joints with world positions, humanoid roles and mesh parts.


class Joint:
    def __init__(self, name, parent, pos, role, deform, part, aim, pre):
        self.name, self.parent, self.pos, self.role = name, parent, pos, role
        self.deform, self.part, self.aim, self.pre = deform, part, aim, pre
        self.children = []


class Rig:
    def __init__(self, name, body, exporter):
        self.name = name
        self.body = body
        self.H = body.H
        self.exporter = exporter
        self.joints = {}
        self.order = []

    def j(self, name, parent, pos, role=None, deform=True, part=None, aim=None, pre=None):
        """Adds a joint. `part` describes its mesh box (see `box`), `aim` the child (or point)
        its bone points to, `pre` an assimp-style pre-rotation node above it (degrees about X)."""
        assert name not in self.joints, name
        jt = Joint(name, parent, pos, role, deform, part, aim, pre)
        self.joints[name] = jt
        self.order.append(name)
        if parent is not None:
            self.joints[parent].children.append(name)
        return name

    def order_dfs(self):
        """Joints depth first, children in the order they were added."""
        out = []
        for n in self.order:
            if self.joints[n].parent is None:
                out += self.subtree(n)
        return out

    def subtree(self, name):
        out = [name]
        for c in self.joints[name].children:
            out += self.subtree(c)
        return out

    def transform_points(self, names, f):
        for n in names:
            jt = self.joints[n]
            jt.pos = f(jt.pos)
            if jt.part is not None and isinstance(jt.part.get("end"), tuple):
                jt.part["end"] = f(jt.part["end"])
            if isinstance(jt.aim, tuple):
                jt.aim = f(jt.aim)


def box(end, hw, hd, rings=(0.0, 1.0), blend="parent", twist=(), sole=False, blend_w=0.5):
    """A mesh part: a box from the joint to `end` (a joint name or a point), half widths `hw`
    (sideways) and `hd`, rings at the fractions `rings`. The first ring is shared with `blend`
    (a joint name, "parent" for the nearest deforming ancestor, or None) at weight `blend_w`;
    `twist` is a list of (joint, t): helpers sharing the rings near their place `t`; `sole`
    puts the lower corners on the floor."""
    return {"end": end, "hw": hw, "hd": hd, "rings": rings, "blend": blend, "twist": list(twist),
            "sole": sole, "blend_w": blend_w}


# ---------------------------------------------------------------------------------------------
# Body-part builders shared by the rigs (names differ per exporter; the geometry is the body's).


def leg(rig, side, parent, names, roles=("UpperLeg", "LowerLeg", "Foot", "Toes"), end=None,
        twists=(), blend="parent", segments=None, pre=False):
    """Thigh, shin, foot, toes (+ optional end joint). `names` lists thigh, shin, foot, toes;
    `segments` optionally splits thigh/shin into in-chain halves: {index: name}; `twists` are
    (index, name, t) helper siblings."""
    b, H, g = rig.body, rig.H, rig.body.girth
    S = "left" if side == "L" else "right"
    pts = [b.p["thigh" + side], b.p["knee" + side], b.p["ankle" + side], b.p["ball" + side]]
    widths = [(0.045 * H * g, 0.05 * H * g), (0.035 * H * g, 0.038 * H * g), (0.03 * H * g, 0.03 * H), (0.03 * H * g, 0.02 * H)]
    ends = pts[1:] + [b.p["toe" + side]]
    p = parent
    segments = segments or {}
    for i, n in enumerate(names):
        role = (S + roles[i]) if roles[i] else None
        tw = [(tn, t) for (k, tn, t) in twists if k == i]
        sole = i >= 2
        rings = (0.0, 0.5, 1.0) if i < 2 else (0.0, 1.0)
        if i in segments:
            mid = lerp(pts[i], ends[i], 0.5)
            p = rig.j(n, p, pts[i], role, part=box(mid, *widths[i], rings=(0.0, 1.0), blend=blend if i == 0 else "parent"),
                      pre=(25.0 if pre and i == 0 else None))
            p = rig.j(segments[i], p, mid, None, part=box(ends[i], *widths[i], rings=(0.0, 1.0)))
        else:
            p = rig.j(n, p, pts[i], role, part=box(ends[i], *widths[i], rings=rings, twist=tw, sole=sole,
                                                   blend=blend if i == 0 else "parent"),
                      aim=ends[i], pre=(25.0 if pre and i == 0 else None))
        for tn, t in tw:
            rig.j(tn, n, lerp(pts[i], ends[i], t), None, aim=ends[i])
    if end:
        rig.j(end, p, b.p["toe" + side], None, deform=False)


def arm(rig, side, parent, names, end=None, twists=(), segments=None, pre=False, shoulder_blend="parent"):
    """Clavicle, upper arm, forearm, hand (`names`, the clavicle may be None)."""
    b, H, g = rig.body, rig.H, rig.body.girth
    S = "left" if side == "L" else "right"
    keys = ["clav", "shoulder", "elbow", "wrist"]
    ends = ["shoulder", "elbow", "wrist", "handend"]
    roles = ["Shoulder", "UpperArm", "LowerArm", "Hand"]
    widths = [(0.025 * H * g, 0.03 * H * g), (0.028 * H * g, 0.03 * H * g), (0.024 * H * g, 0.025 * H * g), (0.012 * H, 0.035 * H)]
    segments = segments or {}
    p = parent
    for i, n in enumerate(names):
        if n is None:
            continue
        tw = [(tn, t) for (k, tn, t) in twists if k == i]
        start, stop = b.p[keys[i] + side], b.p[ends[i] + side]
        rings = (0.0, 0.5, 1.0) if i in (1, 2) else (0.0, 1.0)
        blend = shoulder_blend if i == 0 else "parent"
        if i in segments:
            mid = lerp(start, stop, 0.5)
            p = rig.j(n, p, start, S + roles[i], part=box(mid, *widths[i], blend=blend), aim=mid,
                      pre=(-30.0 if pre and i == 1 else None))
            p = rig.j(segments[i], p, mid, None, part=box(stop, *widths[i]), aim=stop)
        else:
            p = rig.j(n, p, start, S + roles[i], part=box(stop, *widths[i], rings=rings, twist=tw, blend=blend),
                      aim=stop, pre=(-30.0 if pre and i == 1 else None))
        for tn, t in tw:
            rig.j(tn, n, lerp(start, stop, t), None, aim=stop)
    if end:
        rig.j(end, p, b.p["handend" + side], None, deform=False)
    return p


FINGERS = ("thumb", "index", "middle", "ring", "little")
VRM_FINGER = {"thumb": "Thumb", "index": "Index", "middle": "Middle", "ring": "Ring", "little": "Little"}


def fingers(rig, side, hand, names, metacarpals=None, ends=True):
    """Five fingers below `hand`. `names(finger, k)` names segment k (1..3, 4 for the end joint)
    or returns None; thumbs map to metacarpal/proximal/distal, the others to
    proximal/intermediate/distal. `metacarpals(finger)` optionally names a palm joint between
    the hand and a finger."""
    b, H = rig.body, rig.H
    S = "left" if side == "L" else "right"
    for finger in FINGERS:
        parent = hand
        if metacarpals and finger != "thumb" and metacarpals(finger):
            m = metacarpals(finger)
            rig.j(m, hand, b.p[finger + "0" + side], None,
                  part=box(b.p[finger + "1" + side], 0.004 * H, 0.008 * H, blend="parent"), aim=b.p[finger + "1" + side])
            parent = m
        segs = ("Metacarpal", "Proximal", "Distal") if finger == "thumb" else ("Proximal", "Intermediate", "Distal")
        for k in (1, 2, 3):
            n = names(finger, k)
            start, stop = b.p[f"{finger}{k}{side}"], b.p[f"{finger}{k + 1}{side}"]
            r = 0.0065 * H if finger == "thumb" else 0.0055 * H
            parent = rig.j(n, parent, start, S + VRM_FINGER[finger] + segs[k - 1],
                           part=box(stop, r, r * 0.85, blend="parent"), aim=stop)
        if ends and names(finger, 4):
            rig.j(names(finger, 4), parent, b.p[f"{finger}4{side}"], None, deform=False)
    rig.joints[hand].part["rings"] = (0.0, 1.0)


def torso(rig, parent, spine_names, spine_roles):
    """Spine joints from the hips upwards; returns the last."""
    b, H, g = rig.body, rig.H, rig.body.girth
    pts = b.spine(len(spine_names))
    p = parent
    for i, n in enumerate(spine_names):
        stop = pts[i + 1] if i + 1 < len(pts) else b.p["neck"]
        t = i / max(1, len(pts) - 1)
        hw = (0.085 + 0.035 * t) * H * g
        p = rig.j(n, p, pts[i], spine_roles[i] if spine_roles else None,
                  part=box(stop, hw, 0.06 * H * g, rings=(0.0, 1.0)), aim=stop)
    return p


def hips_part(rig, spine_start):
    """The pelvis box: from below the hips joint up to the first spine joint, unblended."""
    H, g = rig.H, rig.body.girth
    return box(spine_start, 0.095 * H * g, 0.065 * H * g, rings=(-0.9, 0.0, 1.0), blend=None, blend_w=0.0)


def head(rig, parent, name, neck_names, neck_roles=("neck",), end=None, eyes=None, jaw=None, jaw_parent=None):
    """Neck chain, head (+ optional end joint, eyes, jaw)."""
    b, H = rig.body, rig.H
    hh = b.head_frac * H
    pts = b.neck_chain(len(neck_names))
    p = parent
    for i, n in enumerate(neck_names):
        stop = pts[i + 1] if i + 1 < len(pts) else b.p["head"]
        role = neck_roles[i] if i < len(neck_roles) else None
        p = rig.j(n, p, pts[i], role, part=box(stop, 0.03 * H, 0.03 * H), aim=stop)
    hd = rig.j(name, p, b.p["head"], "head", part=box(b.p["headtop"], 0.4 * hh, 0.5 * hh, rings=(0.0, 0.5, 1.0)),
               aim=b.p["headtop"])
    if end:
        rig.j(end, hd, b.p["headtop"], None, deform=False)
    under = jaw_parent or hd
    if eyes:
        for side, n in zip("LR", eyes):
            e = b.p["eye" + side]
            rig.j(n, under, e, ("left" if side == "L" else "right") + "Eye",
                  part=box(add(e, (0.0, 0.0, 0.12 * hh)), 0.07 * hh, 0.07 * hh, blend=None), aim=add(e, (0.0, 0.0, 0.12 * hh)))
    if jaw:
        rig.j(jaw, under, b.p["jaw"], "jaw", part=box(b.p["chin"], 0.25 * hh, 0.08 * hh, blend=None), aim=b.p["chin"])
    return hd


# ---------------------------------------------------------------------------------------------
# The rigs. Each returns a Rig plus its export settings.


def spine_roles(n, chest_at=None):
    """VRM roles of `n` spine joints: spine first, upperChest last (the shoulders' parent),
    chest the lower middle one (or `chest_at`)."""
    if n == 1:
        return ["spine"]
    if n == 2:
        return ["spine", "chest"]
    roles = [None] * n
    roles[0], roles[-1] = "spine", "upperChest"
    roles[chest_at if chest_at is not None else (n - 1) // 2] = "chest"
    return roles


def mixamo():
    r = Rig("mixamo_tpose", Body(1.78), "Mixamo (FBX auto-rigger), converted to glTF")
    m = "mixamorig:"
    b = r.body
    sp = b.spine(3)
    r.j(m + "Hips", None, b.p["hips"], "hips", part=hips_part(r, sp[0]), aim=sp[0])
    top = torso(r, m + "Hips", [m + "Spine", m + "Spine1", m + "Spine2"], spine_roles(3))
    head(r, top, m + "Head", [m + "Neck"], end=m + "HeadTop_End")
    for s, L in (("L", "Left"), ("R", "Right")):
        hand = arm(r, s, top, [m + L + "Shoulder", m + L + "Arm", m + L + "ForeArm", m + L + "Hand"])
        fingers(r, s, hand, lambda f, k, L=L: f"{m}{L}Hand{ {'little': 'Pinky'}.get(f, f.capitalize()) }{k}")
        leg(r, s, m + "Hips", [m + L + "UpLeg", m + L + "Leg", m + L + "Foot", m + L + "ToeBase"], end=m + L + "Toe_End")
    return r, dict(pose="T", up="Y", units="cm", bones="y", nodes="trs", front="+Z",
                   wrappers=[("Armature", None, 0.01)], skeleton=True, weights="f32", order="dfs",
                   features=["Mixamo names", "3 spine joints", "fingers with end joints", "T-pose",
                             "Y-up", "centimetres under a 0.01 root scale", "bones along Y"])


def unreal():
    r = Rig("unreal_mannequin", Body(1.80, leg=0.50, shoulder=0.11), "Unreal Engine 5 mannequin, exported to glTF")
    b = r.body
    r.j("root", None, b.p["floor"], None, deform=False, aim=None)
    sp = b.spine(5)
    r.j("pelvis", "root", b.p["hips"], "hips", part=hips_part(r, sp[0]), aim=sp[0])
    top = torso(r, "pelvis", [f"spine_0{i}" for i in range(1, 6)], spine_roles(5))
    head(r, top, "head", ["neck_01", "neck_02"])
    for s, l in (("L", "l"), ("R", "r")):
        hand = arm(r, s, top, [f"clavicle_{l}", f"upperarm_{l}", f"lowerarm_{l}", f"hand_{l}"],
                   twists=[(1, f"upperarm_twist_01_{l}", 0.05), (1, f"upperarm_twist_02_{l}", 0.4),
                           (2, f"lowerarm_twist_02_{l}", 0.5), (2, f"lowerarm_twist_01_{l}", 0.95)])
        fn = {"thumb": "thumb", "index": "index", "middle": "middle", "ring": "ring", "little": "pinky"}
        fingers(r, s, hand, lambda f, k, l=l: f"{fn[f]}_0{k}_{l}" if k < 4 else None,
                metacarpals=lambda f, l=l: f"{fn[f]}_metacarpal_{l}")
        leg(r, s, "pelvis", [f"thigh_{l}", f"calf_{l}", f"foot_{l}", f"ball_{l}"],
            twists=[(0, f"thigh_twist_01_{l}", 0.3), (1, f"calf_twist_01_{l}", 0.6)])
    # IK targets: non-deforming joints under the root, on the feet and hands.
    r.j("ik_foot_root", "root", b.p["floor"], None, deform=False)
    r.j("ik_foot_l", "ik_foot_root", b.p["ankleL"], None, deform=False)
    r.j("ik_foot_r", "ik_foot_root", b.p["ankleR"], None, deform=False)
    r.j("ik_hand_root", "root", b.p["floor"], None, deform=False)
    r.j("ik_hand_gun", "ik_hand_root", b.p["wristR"], None, deform=False)
    r.j("ik_hand_l", "ik_hand_gun", b.p["wristL"], None, deform=False)
    r.j("ik_hand_r", "ik_hand_gun", b.p["wristR"], None, deform=False)
    return r, dict(pose="A", up="Z", units="cm", bones="x", nodes="trs", front="+Z",
                   wrappers=[("SkeletalMeshRoot", -90.0, 0.01)], skeleton=True, weights="u16", joints16=True,
                   order="bfs",
                   features=["Unreal names", "root bone at the floor under the pelvis", "5 spine joints", "2 neck joints",
                             "twist bones beside the arm and leg bones", "finger metacarpals", "IK helper joints",
                             "A-pose", "Z-up under a -90 X root", "centimetres under a 0.01 root scale", "bones along X",
                             "unorm16 weights"])


def rigify():
    r = Rig("rigify_deform", Body(1.65, head=0.135, shoulder=0.105, girth=0.92), "Blender Rigify, deform bones, glTF Separate export")
    b = r.body
    sp = b.spine(3)
    r.j("DEF-spine", None, b.p["hips"], "hips", part=hips_part(r, sp[0]), aim=sp[0])
    top = torso(r, "DEF-spine", ["DEF-spine.001", "DEF-spine.002", "DEF-spine.003"], spine_roles(3))
    head(r, top, "DEF-spine.006", ["DEF-spine.004", "DEF-spine.005"], neck_roles=("neck",),
         eyes=["DEF-eye.L", "DEF-eye.R"], jaw="DEF-jaw")
    for s in "LR":
        hand = arm(r, s, top, [f"DEF-shoulder.{s}", f"DEF-upper_arm.{s}", f"DEF-forearm.{s}", f"DEF-hand.{s}"],
                   segments={1: f"DEF-upper_arm.{s}.001", 2: f"DEF-forearm.{s}.001"})
        fn = {"thumb": "thumb", "index": "f_index", "middle": "f_middle", "ring": "f_ring", "little": "f_pinky"}
        fingers(r, s, hand, lambda f, k, s=s: f"DEF-{fn[f]}.0{k}.{s}" if k < 4 else None,
                metacarpals=lambda f, s=s: f"DEF-palm.0{FINGERS.index(f)}.{s}")
        leg(r, s, "DEF-spine", [f"DEF-thigh.{s}", f"DEF-shin.{s}", f"DEF-foot.{s}", f"DEF-toe.{s}"],
            segments={0: f"DEF-thigh.{s}.001", 1: f"DEF-shin.{s}.001"})
        x = 1 if s == "L" else -1
        r.j(f"DEF-pelvis.{s}", "DEF-spine", b.p["hips"], None,
            part=box(add(b.p["hips"], (x * 0.09 * r.H, -0.02 * r.H, 0.03 * r.H)), 0.02 * r.H, 0.03 * r.H, blend="parent"))
        chest = b.spine(3)[2]
        r.j(f"DEF-breast.{s}", top, add(chest, (x * 0.05 * r.H, 0.0, 0.05 * r.H)), None,
            part=box(add(chest, (x * 0.055 * r.H, -0.01 * r.H, 0.09 * r.H)), 0.025 * r.H, 0.025 * r.H, blend="parent"))
    return r, dict(pose="A", up="Y", units="m", bones="y", nodes="trs", front="+Z", wrappers=[],
                   skeleton=False, weights="f32", order="dfs", separate=True,
                   features=["Rigify DEF- names", "hips named spine", "3 spine joints", "2 neck joints",
                             "upper arm, forearm, thigh and shin split in two in-chain segments", "fingers with palm bones",
                             "eyes and jaw", "A-pose", "Y-up", "metres", "bones along Y", ".gltf with a separate .bin"])


def biped():
    r = Rig("biped_max", Body(1.95, leg=0.50, shoulder=0.12, girth=1.08), "3ds Max Biped, FBX converted by assimp")
    b = r.body
    r.j("Bip01", None, b.p["hips"], None, deform=False)
    r.j("Bip01 Footsteps", "Bip01", b.p["floor"], None, deform=False)
    sp = b.spine(3)
    r.j("Bip01 Pelvis", "Bip01", b.p["hips"], "hips", part=hips_part(r, sp[0]), aim=sp[0])
    spine = r.j("Bip01 Spine", "Bip01 Pelvis", sp[0], "spine", part=box(sp[1], 0.085 * r.H, 0.06 * r.H), aim=sp[1])
    s1 = r.j("Bip01 Spine1", spine, sp[1], "chest", part=box(sp[2], 0.1 * r.H, 0.06 * r.H), aim=sp[2])
    s2 = r.j("Bip01 Spine2", s1, sp[2], "upperChest", part=box(b.p["neck"], 0.12 * r.H, 0.06 * r.H), aim=b.p["neck"])
    neck = r.j("Bip01 Neck", s2, b.p["neck"], "neck", part=box(b.p["head"], 0.03 * r.H, 0.03 * r.H), aim=b.p["head"])
    head(r, neck, "Bip01 Head", [], end="Bip01 HeadNub")
    for s in "LR":
        hand = arm(r, s, neck, [f"Bip01 {s} Clavicle", f"Bip01 {s} UpperArm", f"Bip01 {s} Forearm", f"Bip01 {s} Hand"],
                   shoulder_blend="Bip01 Spine2")
        f0 = r.j(f"Bip01 {s} Finger0", hand, b.p["index1" + s], None,
                 part=box(b.p["index4" + s], 0.01 * r.H, 0.03 * r.H, blend="parent"), aim=b.p["index4" + s])
        r.j(f"Bip01 {s} Finger0Nub", f0, b.p["index4" + s], None, deform=False)
        leg(r, s, "Bip01 Spine", [f"Bip01 {s} Thigh", f"Bip01 {s} Calf", f"Bip01 {s} Foot", f"Bip01 {s} Toe0"],
            end=f"Bip01 {s} Toe0Nub", blend="Bip01 Pelvis")
    return r, dict(pose="T", up="Z", units="cm", bones="x", nodes="matrix", front="+Z",
                   wrappers=[("RootNode", -90.0, 0.01)], skeleton=False, weights="f32", order="name",
                   features=["3ds Max Biped names", "centre of mass Bip01 above Bip01 Pelvis",
                             "thighs under Bip01 Spine", "clavicles under the neck", "Footsteps and Nub joints",
                             "3 spine joints", "T-pose", "Z-up under a -90 X root",
                             "centimetres under a 0.01 root scale", "bones along X", "matrix nodes"])


def daz():
    r = Rig("daz_genesis", Body(1.70, head=0.125, leg=0.50, shoulder=0.105, girth=0.9), "Daz Genesis 8, exported to glTF")
    b = r.body
    sp = b.spine(4)
    r.j("hip", None, b.p["hips"], "hips", deform=False)
    r.j("pelvis", "hip", b.p["hips"], None, part=box(sp[0], 0.095 * r.H * 0.9, 0.065 * r.H * 0.9, rings=(-0.9, 0.0, 1.0), blend=None),
        aim=(0.0, b.p["thighL"][1] - 0.05 * r.H, 0.0))
    top = torso(r, "hip", ["abdomenLower", "abdomenUpper", "chestLower", "chestUpper"], spine_roles(4, chest_at=2))
    head(r, top, "head", ["neckLower", "neckUpper"], eyes=["lEye", "rEye"], jaw="lowerJaw")
    for s in "LR":
        l = s.lower()
        hand = arm(r, s, top, [f"{l}Collar", f"{l}ShldrBend", f"{l}ForearmBend", f"{l}Hand"],
                   segments={1: f"{l}ShldrTwist", 2: f"{l}ForearmTwist"})
        fn = {"thumb": "Thumb", "index": "Index", "middle": "Mid", "ring": "Ring", "little": "Pinky"}
        fingers(r, s, hand, lambda f, k, l=l: f"{l}{fn[f]}{k}" if k < 4 else None,
                metacarpals=lambda f, l=l: f"{l}Carpal{FINGERS.index(f)}")
        leg(r, s, "pelvis", [f"{l}ThighBend", f"{l}Shin", f"{l}Foot", f"{l}Toe"], segments={0: f"{l}ThighTwist"})
    # Genesis puts lMetatarsals between the foot and the toes: reparent the toes under it.
    for s in "LR":
        l = s.lower()
        foot, toe = r.joints[f"{l}Foot"], r.joints[f"{l}Toe"]
        mid = lerp(foot.pos, toe.pos, 0.5)
        r.joints[foot.name].children.remove(toe.name)
        r.j(f"{l}Metatarsals", foot.name, mid, None, deform=False, aim=toe.pos)
        toe.parent = f"{l}Metatarsals"
        r.joints[f"{l}Metatarsals"].children.append(toe.name)
    return r, dict(pose="A", up="Y", units="cm", bones="none", nodes="trs", front="+Z",
                   wrappers=[("Genesis8Female", None, 0.01)], skeleton=False, weights="f32", order="dfs",
                   features=["Daz names", "hip above a sibling pelvis that carries the legs",
                             "abdomenLower, abdomenUpper, chestLower, chestUpper", "in-chain twist bones (lShldrTwist)",
                             "carpal and metatarsal joints", "fingers", "eyes and jaw (lowerJaw)", "A-pose", "Y-up",
                             "centimetres under a 0.01 root scale", "no joint rotations (translations only)"])


def character_creator():
    r = Rig("cc_base", Body(1.62, head=0.135, leg=0.48, shoulder=0.105, girth=0.95), "Reallusion Character Creator 3, FBX to glTF")
    b = r.body
    sp = b.spine(3)
    r.j("CC_Base_BoneRoot", None, b.p["floor"], None, deform=False)
    r.j("CC_Base_Hip", "CC_Base_BoneRoot", b.p["hips"], "hips", deform=False)
    r.j("CC_Base_Pelvis", "CC_Base_Hip", b.p["hips"], None, part=hips_part(r, sp[0]),
        aim=(0.0, b.p["thighL"][1] - 0.05 * r.H, 0.0))
    top = torso(r, "CC_Base_Hip", ["CC_Base_Waist", "CC_Base_Spine01", "CC_Base_Spine02"], spine_roles(3))
    hd = head(r, top, "CC_Base_Head", ["CC_Base_NeckTwist01", "CC_Base_NeckTwist02"])
    facial = r.j("CC_Base_FacialBone", hd, add(b.p["head"], (0.0, 0.02 * r.H, 0.0)), None, deform=False)
    hh = b.head_frac * r.H
    for side, n in zip("LR", ["CC_Base_L_Eye", "CC_Base_R_Eye"]):
        e = b.p["eye" + side]
        r.j(n, facial, e, ("left" if side == "L" else "right") + "Eye",
            part=box(add(e, (0.0, 0.0, 0.12 * hh)), 0.07 * hh, 0.07 * hh, blend=None))
    r.j("CC_Base_JawRoot", facial, b.p["jaw"], "jaw", part=box(b.p["chin"], 0.25 * hh, 0.08 * hh, blend=None), aim=b.p["chin"])
    for s in "LR":
        hand = arm(r, s, top, [f"CC_Base_{s}_Clavicle", f"CC_Base_{s}_Upperarm", f"CC_Base_{s}_Forearm", f"CC_Base_{s}_Hand"],
                   twists=[(1, f"CC_Base_{s}_UpperarmTwist01", 0.1), (2, f"CC_Base_{s}_ForearmTwist01", 0.8)])
        r.j(f"CC_Base_{s}_ElbowShareBone", f"CC_Base_{s}_Forearm", b.p["elbow" + s], None, deform=False)
        leg(r, s, "CC_Base_Pelvis", [f"CC_Base_{s}_Thigh", f"CC_Base_{s}_Calf", f"CC_Base_{s}_Foot", f"CC_Base_{s}_ToeBase"],
            twists=[(0, f"CC_Base_{s}_ThighTwist01", 0.2), (1, f"CC_Base_{s}_CalfTwist01", 0.5)])
    return r, dict(pose="T", up="Z", units="cm", bones="x", nodes="trs", front="+Z",
                   wrappers=[("RL_BoneRoot_Offset", -90.0, None), ("Scale", None, 0.01)], skeleton=False,
                   weights="u8", order="reverse",
                   features=["Character Creator names", "root at the floor", "hip above a sibling pelvis that carries the legs",
                             "3 spine joints (Waist, Spine01, Spine02)", "neck named NeckTwist01/02", "twist bones",
                             "eyes and jaw under a facial bone", "T-pose", "Z-up under a -90 X root",
                             "centimetres under a separate 0.01 scale node", "bones along X", "unorm8 weights"])


def vroid():
    r = Rig("vroid_avatar", Body(1.45, head=0.17, leg=0.47, shoulder=0.095, upper=0.16, fore=0.14, hand=0.1, girth=0.85),
            "VRoid Studio (VRM 0.x, facing -Z), its glTF")
    b = r.body
    sp = b.spine(3)
    r.j("Root", None, b.p["floor"], None, deform=False)
    r.j("J_Bip_C_Hips", "Root", b.p["hips"], "hips", part=hips_part(r, sp[0]), aim=sp[0])
    top = torso(r, "J_Bip_C_Hips", ["J_Bip_C_Spine", "J_Bip_C_Chest", "J_Bip_C_UpperChest"], spine_roles(3))
    hd = head(r, top, "J_Bip_C_Head", ["J_Bip_C_Neck"])
    hh = b.head_frac * r.H
    for side, n in zip("LR", ["J_Adj_L_FaceEye", "J_Adj_R_FaceEye"]):
        e = b.p["eye" + side]
        r.j(n, hd, e, ("left" if side == "L" else "right") + "Eye",
            part=box(add(e, (0.0, 0.0, 0.12 * hh)), 0.07 * hh, 0.07 * hh, blend=None))
    # Hair: two chains of secondary (spring) bones from the back of the head.
    for k, x in ((1, 0.25), (2, -0.25)):
        h0 = add(b.p["head"], (x * hh, 0.8 * hh, -0.45 * hh))
        h1 = add(h0, (0.0, -0.35 * hh, -0.15 * hh))
        h2 = add(h1, (0.0, -0.35 * hh, -0.05 * hh))
        r.j(f"J_Sec_Hair1_0{k}", hd, h0, None, part=box(h1, 0.12 * hh, 0.05 * hh, blend="parent"), aim=h1)
        r.j(f"J_Sec_Hair2_0{k}", f"J_Sec_Hair1_0{k}", h1, None, part=box(h2, 0.1 * hh, 0.04 * hh, blend="parent"), aim=h2)
    for s in "LR":
        hand = arm(r, s, top, [f"J_Bip_{s}_Shoulder", f"J_Bip_{s}_UpperArm", f"J_Bip_{s}_LowerArm", f"J_Bip_{s}_Hand"])
        fn = {"thumb": "Thumb", "index": "Index", "middle": "Middle", "ring": "Ring", "little": "Little"}
        fingers(r, s, hand, lambda f, k, s=s: f"J_Bip_{s}_{fn[f]}{k}" if k < 4 else None)
        leg(r, s, "J_Bip_C_Hips", [f"J_Bip_{s}_UpperLeg", f"J_Bip_{s}_LowerLeg", f"J_Bip_{s}_Foot", f"J_Bip_{s}_ToeBase"])
        x = 1 if s == "L" else -1
        chest = sp[2]
        b1 = add(chest, (x * 0.045 * r.H, 0.0, 0.03 * r.H))
        b2 = add(b1, (x * 0.005 * r.H, -0.01 * r.H, 0.04 * r.H))
        r.j(f"J_Sec_{s}_Bust1", top, b1, None, part=box(b2, 0.03 * r.H, 0.03 * r.H, blend="parent"), aim=b2)
        r.j(f"J_Sec_{s}_Bust2", f"J_Sec_{s}_Bust1", b2, None, deform=False)
    return r, dict(pose="T", up="Y", units="m", bones="none", nodes="trs", front="-Z", wrappers=[],
                   skeleton=False, weights="f32", order="dfs",
                   features=["VRoid names (J_Bip_, J_Adj_, J_Sec_)", "Root joint at the floor", "3 spine joints",
                             "fingers", "eyes (J_Adj_L_FaceEye)", "hair and bust spring bones", "large head",
                             "T-pose", "Y-up, facing -Z (VRM 0.x)", "metres", "no joint rotations"])


def makehuman():
    r = Rig("makehuman_default", Body(1.68, head=0.13, leg=0.49, shoulder=0.11, girth=1.15),
            "MakeHuman default skeleton, via Blender's FBX route")
    b = r.body
    sp = b.spine(5)
    r.j("root", None, b.p["hips"], "hips", part=hips_part(r, sp[0]), aim=sp[0])
    top = torso(r, "root", ["spine05", "spine04", "spine03", "spine02", "spine01"], spine_roles(5))
    head(r, top, "head", ["neck01", "neck02", "neck03"], eyes=["eye.L", "eye.R"], jaw="jaw")
    for s in "LR":
        x = 1 if s == "L" else -1
        clav = r.j(f"clavicle.{s}", top, b.p["clav" + s], f"{'left' if s == 'L' else 'right'}Shoulder",
                   part=box(lerp(b.p["clav" + s], b.p["shoulder" + s], 0.7), 0.025 * r.H, 0.03 * r.H), aim=b.p["shoulder" + s])
        sh = lerp(b.p["clav" + s], b.p["shoulder" + s], 0.7)
        r.j(f"shoulder01.{s}", clav, sh, None, part=box(b.p["shoulder" + s], 0.03 * r.H, 0.03 * r.H), aim=b.p["shoulder" + s])
        arm(r, s, f"shoulder01.{s}", [None, f"upperarm01.{s}", f"lowerarm01.{s}", f"wrist.{s}"],
            segments={1: f"upperarm02.{s}", 2: f"lowerarm02.{s}"})
        pelvis = r.j(f"pelvis.{s}", "root", add(b.p["hips"], (x * 0.02 * r.H, -0.01 * r.H, 0.0)), None, deform=False,
                     aim=b.p["thigh" + s])
        leg(r, s, pelvis, [f"upperleg01.{s}", f"lowerleg01.{s}", f"foot.{s}", f"toe1-1.{s}"],
            segments={0: f"upperleg02.{s}", 1: f"lowerleg02.{s}"}, blend="root")
        chest = sp[4]
        r.j(f"breast.{s}", top, add(chest, (x * 0.05 * r.H, -0.02 * r.H, 0.05 * r.H)), None, deform=False)
    return r, dict(pose="down", up="Z", units="m", bones="y", nodes="trs", front="+Z",
                   wrappers=[("Armature", -90.0, None)], skeleton=False, weights="u8", order="bfs",
                   features=["MakeHuman names (upperarm01.L, spine05..spine01)", "hips named root",
                             "each leg under its own sided pelvis joint", "5 spine joints", "3 neck joints",
                             "clavicle and shoulder01 joints", "in-chain limb segments", "eyes and jaw", "arms down",
                             "Z-up under a -90 X root", "metres", "bones along Y", "unorm8 weights"])


def assimp_layout():
    r = Rig("assimp_pelvis", Body(1.85, head=0.125, leg=0.51, shoulder=0.12, girth=1.05), "assimp conversion (Pelvis_L/Pelvis_T/LowerPelvis layout)")
    b = r.body
    sp = b.spine(4)
    r.j("Pelvis_L", None, b.p["hips"], "hips", deform=False)
    r.j("Pelvis_T", "Pelvis_L", b.p["hips"], None, deform=False, aim=sp[0])
    top = torso(r, "Pelvis_T", ["Spine1", "Spine2", "Spine3", "Spine4"], spine_roles(4))
    head(r, top, "Head", ["Neck"], end="Head_End")
    r.j("LowerPelvis", "Pelvis_L", b.p["hips"], None, part=hips_part(r, sp[0]), aim=(0.0, b.p["thighL"][1], 0.0))
    for s in "LR":
        arm(r, s, top, [f"Clavicle_{s}", f"UpperArm_{s}", f"Forearm_{s}", f"Hand_{s}"], pre=True)
        leg(r, s, "LowerPelvis", [f"Thigh_{s}", f"Calf_{s}", f"Foot_{s}", f"Toe_{s}"], pre=True)
    return r, dict(pose="down", up="Y", units="m", bones="x", nodes="matrix", front="+Z",
                   wrappers=[], skeleton=False, weights="f32", order="name", origin="hips", prerotation=True,
                   features=["assimp layout: Pelvis_L -> Pelvis_T -> Spine1..4, legs under LowerPelvis",
                             "non-deforming joints between pelvis and spine", "4 spine joints",
                             "$AssimpFbx$_PreRotation nodes (not joints) above the thighs and upper arms",
                             "origin at the hips (floor below 0)", "arms down", "Y-up", "metres", "bones along X",
                             "matrix nodes"])


def unnamed():
    r = Rig("unnamed_child", Body(1.20, head=0.18, leg=0.45, shoulder=0.11, upper=0.16, fore=0.14, hand=0.1, foot=0.14, girth=0.95),
            "Blender armature with default bone names")
    names = iter(["Bone"] + [f"Bone.{i:03d}" for i in range(1, 40)])
    nx = lambda: next(names)
    b = r.body
    sp = b.spine(2)
    hips = r.j(nx(), None, b.p["hips"], "hips", part=hips_part(r, sp[0]), aim=sp[0])
    top = torso(r, hips, [nx(), nx()], spine_roles(2))
    # Blender numbers bones in the order they were made: the neck before the head.
    neck = nx()
    head(r, top, "__head__", [neck])
    _rename(r, "__head__", nx())
    for s in "LR":
        arm(r, s, top, [nx(), nx(), nx(), nx()])
    for s in "LR":
        leg(r, s, hips, [nx(), nx(), nx(), nx()])
    return r, dict(pose="down", up="Y", units="m", bones="y", nodes="trs", front="+Z", wrappers=[("Armature", None, None)],
                   skeleton=False, weights="f32", order="dfs",
                   features=["unnamed (Bone, Bone.001, ...)", "2 spine joints", "child proportions",
                             "arms down", "Y-up", "metres", "bones along Y"])


def _rename(r, old, new):
    jt = r.joints.pop(old)
    jt.name = new
    r.joints[new] = jt
    r.order[r.order.index(old)] = new
    if jt.parent:
        ch = r.joints[jt.parent].children
        ch[ch.index(old)] = new
    for c in jt.children:
        r.joints[c].parent = new


def quaternius():
    r = Rig("lowpoly_chibi", Body(0.95, head=0.30, leg=0.36, shoulder=0.11, hip=0.07, upper=0.12, fore=0.11, hand=0.08,
                                  neck=0.02, foot=0.16, girth=1.3),
            "low-poly game character (Quaternius-style names), Blender glTF export")
    b = r.body
    sp = b.spine(1)
    r.j("Hips", None, b.p["hips"], "hips", part=hips_part(r, sp[0]), aim=sp[0])
    top = torso(r, "Hips", ["Torso"], spine_roles(1))
    head(r, top, "Head", ["Neck"])
    for s in "LR":
        arm(r, s, top, [f"Shoulder.{s}", f"UpperArm.{s}", f"LowerArm.{s}", f"Fist.{s}"])
        leg(r, s, "Hips", [f"UpperLeg.{s}", f"LowerLeg.{s}", f"Foot.{s}", f"Toes.{s}"])
    return r, dict(pose="A", up="Y", units="m", bones="y", nodes="trs", front="+Z", wrappers=[], skeleton=False,
                   weights="u8", order="dfs",
                   features=["game-asset names (UpperArm.L, Fist.L)", "1 spine joint", "chibi proportions (head 30% of the height)",
                             "A-pose", "Y-up", "metres", "bones along Y", "unorm8 weights"])


def maya():
    r = Rig("maya_humanik", Body(1.88, head=0.125, leg=0.5, shoulder=0.12, girth=1.1), "Maya HumanIK character, FBX2glTF")
    b = r.body
    c = "Character1_"
    sp = b.spine(2)
    r.j(c + "Reference", None, b.p["floor"], None, deform=False)
    r.j(c + "Hips", c + "Reference", b.p["hips"], "hips", part=hips_part(r, sp[0]), aim=sp[0])
    top = torso(r, c + "Hips", [c + "Spine", c + "Spine1"], spine_roles(2))
    head(r, top, c + "Head", [c + "Neck"])
    for s, L in (("L", "Left"), ("R", "Right")):
        arm(r, s, top, [c + L + "Shoulder", c + L + "Arm", c + L + "ForeArm", c + L + "Hand"],
            twists=[(1, c + L + "ArmRoll", 0.5), (2, c + L + "ForeArmRoll", 0.6)])
        leg(r, s, c + "Hips", [c + L + "UpLeg", c + L + "Leg", c + L + "Foot", c + L + "ToeBase"],
            twists=[(0, c + L + "UpLegRoll", 0.5), (1, c + L + "LegRoll", 0.5)])
    return r, dict(pose="T", up="Y", units="cm", bones="x", nodes="trs", front="+Z", wrappers=[("Character1_Ctrl_Root", None, 0.01)],
                   skeleton=True, weights="u16", order="dfs", embedded=True,
                   features=["Maya HumanIK names (Character1_LeftArm)", "Reference joint at the floor", "2 spine joints",
                             "roll bones beside the limbs", "T-pose", "Y-up", "centimetres under a 0.01 root scale",
                             "bones along X (Maya joint orient)", "unorm16 weights", ".gltf with an embedded buffer"])


RIGS = [mixamo, unreal, rigify, biped, daz, character_creator, vroid, makehuman, assimp_layout, unnamed, quaternius, maya]


# ---------------------------------------------------------------------------------------------
# Export: pose, frames, nodes, truth.


def pose_arms(rig, kind):
    """T-pose as built; A-pose 45 degrees; arms down (85 degrees, hands clear of the thighs)."""
    angle = {"T": 0.0, "A": 45.0, "down": 85.0}[kind]
    if angle == 0:
        return
    for side, sign in (("left", -1.0), ("right", 1.0)):
        upper = next(n for n in rig.order if rig.joints[n].role == side + "UpperArm")
        pivot = rig.joints[upper].pos
        R = rot((0.0, 0.0, 1.0), sign * angle)
        names = [n for n in rig.subtree(upper)]
        rig.transform_points(names, lambda p, R=R, pivot=pivot: add(pivot, m3_vec(R, sub(p, pivot))))
    # IK hand joints follow the hands.
    for n in rig.order:
        jt = rig.joints[n]
        if n in ("ik_hand_gun", "ik_hand_r"):
            jt.pos = rig.joints["hand_r"].pos
        if n == "ik_hand_l":
            jt.pos = rig.joints["hand_l"].pos


def world_frames(rig, cfg, front):
    """World rotation of each joint by the exporter's habit (`bones`: none, x, y)."""
    up = (0.0, 1.0, 0.0)
    frames = {}
    for n in rig.order_dfs():  # parents first
        jt = rig.joints[n]
        target = jt.aim
        if target is None and jt.part is not None:
            target = jt.part["end"]
        if isinstance(target, str):
            target = rig.joints[target].pos
        if target is None:
            main = [c for c in jt.children if rig.joints[c].deform or rig.joints[c].children]
            if main:
                target = rig.joints[main[0]].pos
        if cfg["bones"] == "none":
            frames[n] = I3
            continue
        if target is None or length(sub(target, jt.pos)) < 1e-9:
            frames[n] = frames[jt.parent] if jt.parent else I3
            continue
        a = unit(sub(target, jt.pos))
        ref = front if abs(dot(a, front)) < 0.9 else up
        r = unit(sub(ref, mul(a, dot(ref, a))))
        if cfg["bones"] == "y":
            Y, Z = a, r
            X = cross(Y, Z)
        else:
            X, Z = a, r
            Y = cross(Z, X)
        frames[n] = m3_cols(X, Y, Z)
    return frames


class Node:
    def __init__(self, name, parent, world=None, local=None, joint=False):
        self.name, self.parent, self.world, self.local, self.joint = name, parent, world, local, joint
        self.children = []
        self.written = None  # ("trs", t, q, s) or ("matrix", m16)


def written_local(local, form):
    """What the file stores for `local`: TRS or a column-major matrix, 8 significant digits."""
    if form == "matrix":
        cm = [num(local[r][c]) for c in range(4) for r in range(4)]
        cm[3] = cm[7] = cm[11] = 0.0
        cm[15] = 1.0
        return ("matrix", cm)
    lin = m4_lin(local)
    t = tuple(num(v) for v in m4_t(local))
    col = [(lin[0][k], lin[1][k], lin[2][k]) for k in range(3)]
    s = tuple(length(c) for c in col)
    R = m3_cols(*[mul(col[k], 1.0 / s[k]) for k in range(3)])
    q = tuple(num(v) for v in quat_from_m3(R))
    s = tuple(num(v) for v in s)
    return ("trs", t, q, s)


def local_of_written(w):
    if w[0] == "matrix":
        cm = w[1]
        return [[cm[c * 4 + r] for c in range(4)] for r in range(4)]
    _, t, q, s = w
    n = math.sqrt(sum(v * v for v in q))
    R = m3_from_quat(tuple(v / n for v in q))
    lin = tuple(tuple(R[i][k] * s[k] for k in range(3)) for i in range(3))
    return m4(lin, t)


def node_json(node):
    out = {"name": node.name}
    w = node.written
    if w[0] == "matrix":
        ident = [1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0]
        if any(abs(a - b) > 0 for a, b in zip(w[1], ident)):
            out["matrix"] = w[1]
    else:
        _, t, q, s = w
        if any(v != 0 for v in t):
            out["translation"] = list(t)
        if not (q[0] == 0 and q[1] == 0 and q[2] == 0):
            out["rotation"] = list(q)
        if any(v != 1 for v in s):
            out["scale"] = list(s)
    return out


def build(fn):
    rig, cfg = fn()
    H = rig.H
    pose_arms(rig, cfg["pose"])
    # Facing and origin: VRM 0.x faces -Z (a half turn about Y); assimp's origin at the hips.
    front = (0.0, 0.0, 1.0)
    if cfg["front"] == "-Z":
        R = rot((0.0, 1.0, 0.0), 180)
        rig.transform_points(rig.order, lambda p: m3_vec(R, p))
        front = (0.0, 0.0, -1.0)
    offset = (0.0, 0.0, 0.0)
    if cfg.get("origin") == "hips":
        offset = (0.0, -rig.body.y_hips, 0.0)
        rig.transform_points(rig.order, lambda p: add(p, offset))
    floor_y = offset[1]
    frames = world_frames(rig, cfg, front)

    # Wrapper nodes (outer first): (name, X rotation in degrees or None, uniform scale or None).
    nodes = []
    by_name = {}

    def new(node):
        nodes.append(node)
        by_name[node.name] = node
        if node.parent:
            by_name[node.parent].children.append(node.name)
        return node

    parent = None
    world = m4(I3, (0.0, 0.0, 0.0))
    for name, xrot, scale in cfg["wrappers"]:
        lin = I3
        if xrot is not None:
            lin = rot((1.0, 0.0, 0.0), xrot)
        if scale is not None:
            lin = m3_scale(lin, scale)
        local = m4(lin, (0.0, 0.0, 0.0))
        new(Node(name, parent, local=local))
        world = m4_mul(world, local)
        parent = name
    s_world = length((world[0][0], world[1][0], world[2][0]))
    root_parent = parent
    for n in rig.order_dfs():
        jt = rig.joints[n]
        p = jt.parent if jt.parent else root_parent
        W = m4(m3_scale(frames[n], s_world), jt.pos)
        if jt.pre is not None:
            pre_name = f"{n}_$AssimpFbx$_PreRotation"
            Wp = m4(m3_scale(m3_mul(frames[n], rot((1.0, 0.0, 0.0), jt.pre)), s_world), jt.pos)
            new(Node(pre_name, p, world=Wp))
            p = pre_name
        new(Node(n, p, world=W, joint=True))
    # Locals from worlds (the wrappers' are given), then what is written, then FK of that.
    computed = {}

    def world_of(name):
        node = by_name[name]
        if node.world is None:
            pw = world_of(node.parent) if node.parent else m4(I3, (0.0, 0.0, 0.0))
            node.world = m4_mul(pw, node.local)
        return node.world

    for node in nodes:
        if node.local is None:
            pw = world_of(node.parent) if node.parent else m4(I3, (0.0, 0.0, 0.0))
            node.local = m4_mul(m4_inv(pw), node.world)
        form = "matrix" if cfg["nodes"] == "matrix" else "trs"
        node.written = written_local(node.local, form)

    def truth_world(name):
        if name in computed:
            return computed[name]
        node = by_name[name]
        L = local_of_written(node.written)
        Wt = m4_mul(truth_world(node.parent), L) if node.parent else L
        computed[name] = Wt
        return Wt

    truth = {n: truth_world(n) for n in rig.order}
    pos = {n: m4_t(truth[n]) for n in rig.order}

    # Mesh: a box per deforming joint, weights per ring.
    def deform_parent(n):
        p = rig.joints[n].parent
        while p is not None and not rig.joints[p].deform:
            p = rig.joints[p].parent
        return p

    verts, weights, tris = [], [], []
    up = (0.0, 1.0, 0.0)
    for n in rig.order:
        jt = rig.joints[n]
        if jt.part is None or not jt.deform:
            continue
        part = jt.part
        a = pos[n]
        e = part["end"]
        bpt = pos[e] if isinstance(e, str) else e
        axis = unit(sub(bpt, a))
        ref = front if abs(dot(axis, front)) < 0.9 else up
        side = unit(cross(axis, ref))
        up2 = cross(side, axis)
        blend = part["blend"]
        if blend == "parent":
            blend = deform_parent(n)
        base = len(verts)
        rings = part["rings"]
        for t in rings:
            c = lerp(a, bpt, t)
            ring = []
            for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
                v = add(c, add(mul(side, sx * part["hw"]), mul(up2, sy * part["hd"])))
                ring.append(v)
            if part["sole"]:
                ring = [(v[0], floor_y, v[2]) if v[1] < c[1] else v for v in ring]
            w = {n: 1.0}
            if t <= 0.0 and blend is not None and part["blend_w"] > 0 and t == rings[0]:
                w = {n: 1.0 - part["blend_w"], blend: part["blend_w"]}
            for tn, tt in part["twist"]:
                share = max(0.0, 1.0 - abs(t - tt) / 0.5) * 0.6
                if share > 0:
                    for k in w:
                        w[k] *= 1.0 - share
                    w[tn] = w.get(tn, 0.0) + share
            for v in ring:
                verts.append(v)
                weights.append(w)
        nr = len(rings)
        for i in range(nr - 1):
            for k in range(4):
                a0, a1 = base + i * 4 + k, base + i * 4 + (k + 1) % 4
                b0, b1 = a0 + 4, a1 + 4
                tris += [(a0, b1, a1), (a0, b0, b1)]
        last = base + (nr - 1) * 4
        tris += [(base, base + 1, base + 2), (base, base + 2, base + 3), (last, last + 2, last + 1), (last, last + 3, last + 2)]

    joint_list = joint_order(rig, cfg["order"])
    index = {n: i for i, n in enumerate(joint_list)}
    return rig, cfg, nodes, by_name, truth, pos, verts, weights, tris, joint_list, index, floor_y, front


def joint_order(rig, order):
    if order == "dfs":
        return list(rig.order_dfs())
    if order == "bfs":
        roots = [n for n in rig.order if rig.joints[n].parent is None]
        out, q = [], list(roots)
        while q:
            n = q.pop(0)
            out.append(n)
            q += rig.joints[n].children
        return out
    if order == "name":
        return sorted(rig.order)
    if order == "reverse":
        return list(reversed(list(rig.order_dfs())))
    raise ValueError(order)


def quantize(w, total):
    """Weights as integers summing to `total` (largest remainder, ties by order), zeros dropped."""
    items = sorted(w.items(), key=lambda kv: -kv[1])
    s = sum(v for _, v in items)
    raw = [(k, v / s * total) for k, v in items]
    ints = [[k, int(math.floor(x))] for k, x in raw]
    left = total - sum(i for _, i in ints)
    order = sorted(range(len(raw)), key=lambda i: -(raw[i][1] - math.floor(raw[i][1])))
    for i in order[:left]:
        ints[i][1] += 1
    return [(k, i) for k, i in ints if i > 0]


def pad4(b, fill=b"\0"):
    return b + fill * ((4 - len(b) % 4) % 4)


def write_rig(fn):
    rig, cfg, nodes, by_name, truth, pos, verts, weights, tris, joint_list, index, floor_y, front = build(fn)
    n_v = len(verts)
    # Vertex data as float32.
    pos32 = [tuple(f32(c) for c in v) for v in verts]
    lo = [min(v[k] for v in pos32) for k in range(3)]
    hi = [max(v[k] for v in pos32) for k in range(3)]
    kind = cfg["weights"]
    total = {"f32": 64, "u8": 255, "u16": 65535}[kind]
    jbytes, wbytes = bytearray(), bytearray()
    jfmt = "<4H" if cfg.get("joints16") or len(joint_list) > 255 else "<4B"
    max_inf = 0
    for w in weights:
        q = quantize(w, total)
        assert 1 <= len(q) <= 4, (rig.name, w)
        max_inf = max(max_inf, len(q))
        js = [index[k] for k, _ in q] + [0] * (4 - len(q))
        ws = [i for _, i in q] + [0] * (4 - len(q))
        jbytes += struct.pack(jfmt, *js)
        if kind == "f32":
            wbytes += struct.pack("<4f", *[x / 64 for x in ws])
        elif kind == "u8":
            wbytes += struct.pack("<4B", *ws)
        else:
            wbytes += struct.pack("<4H", *ws)
    pbytes = b"".join(struct.pack("<3f", *v) for v in pos32)
    ibytes = b"".join(struct.pack("<3H", *t) for t in tris)
    ibm = bytearray()
    for n in joint_list:
        inv = m4_inv(truth[n])
        cm = [inv[r][c] for c in range(4) for r in range(4)]
        cm[3] = cm[7] = cm[11] = 0.0
        cm[15] = 1.0
        ibm += struct.pack("<16f", *cm)
    bin_ = bytearray()
    views = []
    for data, target in ((pbytes, 34962), (jbytes, 34962), (wbytes, 34962), (ibytes, 34963), (bytes(ibm), None)):
        bin_ = bytearray(pad4(bytes(bin_)))
        v = {"buffer": 0, "byteOffset": len(bin_), "byteLength": len(data)}
        if target:
            v["target"] = target
        views.append(v)
        bin_ += data
    bin_ = pad4(bytes(bin_))
    wcomp = {"f32": 5126, "u8": 5121, "u16": 5123}[kind]
    accessors = [
        {"bufferView": 0, "componentType": 5126, "count": n_v, "type": "VEC3",
         "min": [float(f"{x:.9g}") for x in lo], "max": [float(f"{x:.9g}") for x in hi]},
        {"bufferView": 1, "componentType": 5123 if jfmt == "<4H" else 5121, "count": n_v, "type": "VEC4"},
        {"bufferView": 2, "componentType": wcomp, "count": n_v, "type": "VEC4", **({} if kind == "f32" else {"normalized": True})},
        {"bufferView": 3, "componentType": 5123, "count": len(tris) * 3, "type": "SCALAR"},
        {"bufferView": 4, "componentType": 5126, "count": len(joint_list), "type": "MAT4"},
    ]
    # Node array order: the mesh node first, then the hierarchy depth first (wrappers first).
    order = ["Body"] + [nd.name for nd in nodes]
    node_index = {n: i for i, n in enumerate(order)}
    jnodes = [{"name": "Body", "mesh": 0, "skin": 0}]
    for nd in nodes:
        js = node_json(nd)
        if nd.children:
            js["children"] = [node_index[c] for c in nd.children]
        jnodes.append(js)
    roots = [node_index["Body"]] + [node_index[nd.name] for nd in nodes if nd.parent is None]
    skin = {"name": "Armature", "inverseBindMatrices": 4, "joints": [node_index[n] for n in joint_list]}
    if cfg["skeleton"]:
        skin["skeleton"] = node_index[next(n for n in rig.order if rig.joints[n].parent is None)]
    doc = {
        "asset": {"version": "2.0", "generator": f"rigpose tools/corpus/make.py ({rig.exporter})"},
        "scene": 0,
        "scenes": [{"name": "Scene", "nodes": roots}],
        "nodes": jnodes,
        "meshes": [{"name": "Body", "primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}, "indices": 3}]}],
        "skins": [skin],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(bin_)}],
    }
    files = {}
    if cfg.get("separate"):
        doc["buffers"][0]["uri"] = rig.name + ".bin"
        files[rig.name + ".gltf"] = (json.dumps(doc, indent=1) + "\n").encode()
        files[rig.name + ".bin"] = bin_
        model = rig.name + ".gltf"
    elif cfg.get("embedded"):
        import base64

        doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(bin_).decode()
        files[rig.name + ".gltf"] = (json.dumps(doc, indent=1) + "\n").encode()
        model = rig.name + ".gltf"
    else:
        js = pad4(json.dumps(doc, separators=(",", ":")).encode(), b" ")
        glb = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(js) + 8 + len(bin_))
        glb += struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_), 0x004E4942) + bin_
        files[rig.name + ".glb"] = glb
        model = rig.name + ".glb"

    roles = {}
    for n in rig.order:
        r = rig.joints[n].role
        if r:
            assert r not in roles, (rig.name, r)
            roles[r] = n
    required = ["hips", "spine", "head", "leftUpperLeg", "leftLowerLeg", "leftFoot", "rightUpperLeg", "rightLowerLeg",
                "rightFoot", "leftUpperArm", "leftLowerArm", "leftHand", "rightUpperArm", "rightLowerArm", "rightHand"]
    for r in required:
        assert r in roles, (rig.name, r)
    # Deforming joints of the spine: from the highest spine bone down to the hips.
    spine_joints, j = 0, roles.get("upperChest") or roles.get("chest") or roles["spine"]
    while j != roles["hips"]:
        spine_joints += rig.joints[j].deform
        j = rig.joints[j].parent
    height = hi[1] - lo[1]
    up_axis = {"Y": "+Y", "Z": "+Z"}[cfg["up"]]
    truth_doc = {
        "rig": rig.name,
        "file": model,
        "made_like": rig.exporter,
        "features": cfg["features"],
        "height": num(height, 9),
        "floor": num(lo[1], 9),
        "bounds": {"min": [num(x, 9) for x in lo], "max": [num(x, 9) for x in hi]},
        "up": "+Y",
        "skeleton_up": up_axis,
        "front": cfg["front"],
        "left": "+X" if cfg["front"] == "+Z" else "-X",
        "rest_pose": cfg["pose"],
        "units": cfg["units"],
        "bone_axis": {"none": "none (joints carry no rotation)", "x": "+X towards the child", "y": "+Y towards the child"}[cfg["bones"]],
        "nodes": cfg["nodes"],
        "spine_joints": spine_joints,
        "vertices": n_v,
        "triangles": len(tris),
        "max_influences": max_inf,
        "humanoid": {r: roles[r] for r in ORDERED_BONES if r in roles},
        "joints": {n: [num(c, 9) for c in pos[n]] for n in joint_list},
    }
    assert abs(lo[1] - floor_y) < 1e-6, (rig.name, lo[1], floor_y)
    files[rig.name + ".truth.json"] = (json.dumps(truth_doc, indent=1) + "\n").encode()
    summary = dict(name=rig.name, model=model, joints=len(joint_list), vertices=n_v, triangles=len(tris),
                   features=cfg["features"], exporter=rig.exporter, height=height, max_inf=max_inf,
                   bytes=sum(len(v) for k, v in files.items() if not k.endswith(".truth.json")))
    return files, summary


ORDERED_BONES = [
    "hips", "spine", "chest", "upperChest", "neck", "head", "leftEye", "rightEye", "jaw",
    "leftUpperLeg", "leftLowerLeg", "leftFoot", "leftToes", "rightUpperLeg", "rightLowerLeg", "rightFoot", "rightToes",
    "leftShoulder", "leftUpperArm", "leftLowerArm", "leftHand", "rightShoulder", "rightUpperArm", "rightLowerArm", "rightHand",
] + [f"{s}{f}{seg}" for s in ("left", "right") for f in ("Thumb", "Index", "Middle", "Ring", "Little")
     for seg in (("Metacarpal", "Proximal", "Distal") if f == "Thumb" else ("Proximal", "Intermediate", "Distal"))]


def sources(summaries):
    lines = [
        "# A corpus of varied humanoid rigs",
        "",
        "Made by `tools/corpus/make.py` in this repository (`python3 tools/corpus/make.py`; `--check` verifies",
        "that these files are what it writes, byte for byte). Same licence as the repository (MIT OR Apache-2.0).",
        "",
        "Each rig is a low-poly skinned body (a box around each deforming bone, 1 to 4 influences per",
        "vertex, bound at rest) with the joint layout, names, rest pose, axes and units one exporter writes.",
        "None is a renaming of another: the hierarchies, joint counts, proportions and frames differ.",
        "They imitate what those tools write (from their documented layouts and names); none was exported",
        "by them, and none carries their meshes.",
        "`NAME.truth.json` beside each holds what the generator knows, computed in double precision from",
        "the numbers written to the file (independently of rigpose): the world rest position of every joint,",
        "the VRM 1.0 humanoid map (the joint of each bone), height, floor (lowest rest vertex) and bounds,",
        "up axis (in the world and in the skeleton's own frame), front, rest pose, units and bone axis.",
        "",
        "The truth's humanoid map follows the exporters' own humanoid set-ups: the hips are the joint",
        "above the legs and the spine (not a sibling that carries the legs); spine is the first spine",
        "joint, upperChest the one the shoulders hang from, chest the middle one (the lower middle for an",
        "even count, or the joint named chest); twist, roll, helper, end, metacarpal and IK joints are not",
        "humanoid bones; thumbs map Thumb1/2/3 to metacarpal/proximal/distal.",
        "",
        "| rig | made like | height | joints | vertices | bytes | features |",
        "|---|---|---|---|---|---|---|",
    ]
    for s in summaries:
        lines.append(f"| {s['model']} | {s['exporter']} | {s['height']:.2f} m | {s['joints']} | {s['vertices']} | "
                     f"{s['bytes']} | " + "; ".join(s["features"]) + " |")
    return ("\n".join(lines) + "\n").encode()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="compare with the files on disk; exit 1 on any difference")
    ap.add_argument("--out", default=OUT, help="output folder (default tests/fixtures/corpus)")
    args = ap.parse_args()
    files, summaries = {}, []
    for fn in RIGS:
        f, s = write_rig(fn)
        files.update(f)
        summaries.append(s)
    files["SOURCES.md"] = sources(summaries)
    out = os.path.normpath(args.out)
    if args.check:
        bad = []
        for name, data in sorted(files.items()):
            path = os.path.join(out, name)
            try:
                with open(path, "rb") as fh:
                    if fh.read() != data:
                        bad.append(f"{name}: differs from what make.py writes")
            except FileNotFoundError:
                bad.append(f"{name}: missing")
        present = set(os.listdir(out)) if os.path.isdir(out) else set()
        for extra in sorted(present - set(files)):
            bad.append(f"{extra}: not written by make.py")
        for b in bad:
            print(f"make.py --check: {os.path.join(out, b)}", file=sys.stderr)
        if bad:
            print("make.py --check: run python3 tools/corpus/make.py and commit the result", file=sys.stderr)
            return 1
        print(f"make.py --check: {len(files)} files in {out} are up to date")
        return 0
    os.makedirs(out, exist_ok=True)
    for name, data in sorted(files.items()):
        path = os.path.join(out, name)
        tmp = path + ".tmp"
        with open(tmp, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    for s in summaries:
        print(f"{s['model']}: {s['joints']} joints, {s['vertices']} vertices, {s['bytes']} bytes, {s['height']:.3f} m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
