//! The project's own sample rig: a 25-joint humanoid mannequin, generated as
//! binary glTF (GLB) bytes by [`humanoid_glb`]. It is part of the `rigpose` binary
//! (`rigpose sample`), not of the library: the library poses rigs, this makes one.
//!
//! The rig is built by code rather than shipped as a binary asset so that it
//! is reviewable, free of licensing questions, byte-for-byte reproducible
//! (the same bytes on every call and every machine) and easy to change; tests,
//! examples and docs can all pose the same character.
//!
//! # Conventions
//!
//! * glTF 2.0 axes: +Y is up, the character faces +Z, so its **left is +X**.
//!   Units are metres; the character is about 1.8 m tall with its soles at
//!   y = 0, standing in a T-pose (arms straight out along ±X, palms down).
//! * Every joint's rest transform is a pure translation from its parent
//!   (identity rotation, unit scale), so in the rest pose each joint's local
//!   axes equal the world axes. Rotations in pose files therefore read the
//!   same way for every joint (right-hand rule, positive angle is
//!   counter-clockwise looking down the axis towards the origin):
//!   * `upper_arm.L` about +Z: positive raises the left arm, negative lowers
//!     it (-45° gives an A-pose). `upper_arm.R` is mirrored: positive lowers
//!     the right arm. About +Y, negative swings the left arm forward and
//!     positive swings the right arm forward.
//!   * `thigh.*` about +X: negative swings the leg forward (hip flexion);
//!     `shin.*` about +X: positive bends the knee; `foot.*` about +X:
//!     positive points the toes down.
//!   * `spine`, `chest`, `neck`, `head` about +X: positive bends forward
//!     (the head nods down); about +Y: positive turns towards the
//!     character's left; about +Z: positive leans towards the character's
//!     right.
//!   * `forearm.L` about +Z: positive bends the elbow upwards (used by the
//!     wave); a twist of the hand about +X (the bone axis of both arms) by
//!     -90° turns the palm of the raised left hand forwards.
//! * Inverse bind matrices are the exact inverses of the rest globals, i.e.
//!   translations by minus each joint's world position.
//!
//! # Layout
//!
//! Nodes 0..25 are the joints in `skin.joints` order (node index = joint
//! index); the hierarchy is
//!
//! ```text
//! root                                  on the ground at the origin
//! └─ hips ─ spine ─ chest ─ upper_chest ─ neck ─ head
//!    │                      ├─ shoulder.L ─ upper_arm.L ─ forearm.L ─ hand.L ─ fingers.L
//!    │                      └─ shoulder.R ─ upper_arm.R ─ forearm.R ─ hand.R ─ fingers.R
//!    ├─ thigh.L ─ shin.L ─ foot.L ─ toe.L
//!    └─ thigh.R ─ shin.R ─ foot.R ─ toe.R
//! ```
//!
//! Node 25 is the skinned mesh node `Body` and node 26 the non-joint parent
//! `Armature` of `root`; both are roots of scene 0 (the glTF validator warns
//! when a skinned mesh node has a parent). The skin `Armature` has `root` as
//! its skeleton.
//!
//! The mesh `Body` has two primitives: material `Skin` (torso, neck, arms,
//! legs) and material `Accent` (head, nose, hands, thumbs, feet). Each part
//! is a closed tube swept along a bone axis with elliptic cross-sections
//! and rounded caps; vertices are weighted to their bone and cross-faded to
//! the neighbouring bone with a smoothstep band around each joint, so bends
//! deform smoothly.
//!
//! Two looping animations are included: `Wave` (1 s: raised left arm, the
//! forearm waving) and `Walk` (1 s: thighs and shins swinging in opposition,
//! hips bobbing).

use glam::{Mat4, Quat, Vec3};
use serde_json::{json, Value};
use std::f32::consts::{FRAC_PI_2, TAU};

/// Distance between neighbouring cross-sections of a tube, in metres.
const RING_SPACING: f32 = 0.015;
/// Influences lighter than this are dropped before renormalising.
const MIN_WEIGHT: f32 = 1e-3;

const FLOAT: u32 = 5126;
const UNSIGNED_BYTE: u32 = 5121;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// The spine from `root`: joint names and translations from the previous joint.
const SPINE: [(&str, [f32; 3]); 7] = [
    ("root", [0.0, 0.0, 0.0]),
    ("hips", [0.0, 0.95, 0.0]),
    ("spine", [0.0, 0.10, 0.0]),
    ("chest", [0.0, 0.14, 0.0]),
    ("upper_chest", [0.0, 0.14, 0.0]),
    ("neck", [0.0, 0.17, 0.0]),
    ("head", [0.0, 0.10, 0.0]),
];
/// The left arm, hanging off `upper_chest`; the right arm mirrors it.
const ARM: [(&str, [f32; 3]); 5] = [
    ("shoulder", [0.03, 0.12, 0.0]),
    ("upper_arm", [0.15, 0.0, 0.0]),
    ("forearm", [0.28, 0.0, 0.0]),
    ("hand", [0.26, 0.0, 0.0]),
    ("fingers", [0.09, 0.0, 0.0]),
];
/// The left leg, hanging off `hips`; the right leg mirrors it.
const LEG: [(&str, [f32; 3]); 4] = [
    ("thigh", [0.09, -0.03, 0.0]),
    ("shin", [0.0, -0.42, 0.0]),
    ("foot", [0.0, -0.42, 0.0]),
    ("toe", [0.0, -0.05, 0.13]),
];

/// Builds the sample humanoid as a self-contained GLB file.
pub fn humanoid_glb() -> Vec<u8> {
    let skeleton = Armature::humanoid();
    let mut bin = BinBuilder::default();
    let primitives: Vec<Value> = [body(&skeleton), extremities(&skeleton)]
        .iter()
        .enumerate()
        .map(|(material, primitive)| primitive.write(&mut bin, material))
        .collect();
    let inverse_binds: Vec<f32> = (0..skeleton.joints.len())
        .flat_map(|i| Mat4::from_translation(-skeleton.world(i)).to_cols_array())
        .collect();
    let inverse_binds = bin.floats(&inverse_binds, "MAT4", None, false);
    let animations = [wave(&skeleton, &mut bin), walk(&skeleton, &mut bin)];

    let joint_count = skeleton.joints.len();
    let (body_node, armature_node) = (joint_count, joint_count + 1);
    let mut nodes = skeleton.nodes();
    nodes.push(json!({ "name": "Body", "mesh": 0, "skin": 0 }));
    nodes.push(json!({ "name": "Armature", "children": [0] }));

    let gltf = json!({
        "asset": { "version": "2.0", "generator": "rigpose sample generator" },
        "scene": 0,
        "scenes": [{ "name": "Scene", "nodes": [armature_node, body_node] }],
        "nodes": nodes,
        "skins": [{
            "name": "Armature",
            "skeleton": 0,
            "joints": (0..joint_count).collect::<Vec<_>>(),
            "inverseBindMatrices": inverse_binds,
        }],
        "meshes": [{ "name": "Body", "primitives": primitives }],
        "materials": [
            material("Skin", [0.80, 0.74, 0.68], 0.8),
            material("Accent", [0.46, 0.50, 0.56], 0.6),
        ],
        "animations": animations,
        "accessors": bin.accessors,
        "bufferViews": bin.views,
        "buffers": [{ "byteLength": bin.bytes.len() }],
    });
    let json = serde_json::to_vec(&gltf).expect("glTF JSON serialises");
    rigpose::write_glb(&json, Some(&bin.bytes))
}

/// A JSON number that prints as the shortest decimal which reads back as `x`.
fn num(x: f32) -> Value {
    let shortest: f64 = x.to_string().parse().expect("f32 prints as a number");
    json!(shortest)
}

/// A metallic-roughness material with no textures.
fn material(name: &str, rgb: [f32; 3], roughness: f32) -> Value {
    json!({
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorFactor": [num(rgb[0]), num(rgb[1]), num(rgb[2]), 1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": num(roughness),
        },
    })
}

/// A side of the body.
#[derive(Clone, Copy)]
enum Side {
    Left,
    Right,
}

impl Side {
    const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// Sign of X on this side (the character's left is +X).
    fn sign(self) -> f32 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    /// Rigify-style joint name, e.g. `forearm.L`.
    fn joint(self, bone: &str) -> String {
        let suffix = match self {
            Side::Left => "L",
            Side::Right => "R",
        };
        format!("{bone}.{suffix}")
    }

    /// Mirrors a left-side vector onto this side.
    fn mirror(self, v: Vec3) -> Vec3 {
        Vec3::new(v.x * self.sign(), v.y, v.z)
    }
}

/// A joint in the rest pose.
struct Joint {
    name: String,
    parent: Option<usize>,
    translation: Vec3,
}

/// The joints, parents before children, in `skin.joints` order.
struct Armature {
    joints: Vec<Joint>,
}

impl Armature {
    fn humanoid() -> Self {
        let mut skeleton = Armature { joints: Vec::new() };
        let spine = SPINE
            .iter()
            .map(|&(name, t)| (name.to_string(), Vec3::from(t)));
        skeleton.push_chain(None, spine);
        for (chain, parent) in [(&ARM[..], "upper_chest"), (&LEG[..], "hips")] {
            for side in Side::BOTH {
                let parent = usize::from(skeleton.joint(parent));
                let limb = chain
                    .iter()
                    .map(|&(bone, t)| (side.joint(bone), side.mirror(Vec3::from(t))));
                skeleton.push_chain(Some(parent), limb);
            }
        }
        skeleton
    }

    /// Appends a chain of joints, each the child of the previous one.
    fn push_chain(
        &mut self,
        mut parent: Option<usize>,
        chain: impl Iterator<Item = (String, Vec3)>,
    ) {
        for (name, translation) in chain {
            self.joints.push(Joint {
                name,
                parent,
                translation,
            });
            parent = Some(self.joints.len() - 1);
        }
    }

    /// Index of the joint called `name`.
    fn joint(&self, name: &str) -> u8 {
        let index = self.joints.iter().position(|j| j.name == name);
        let index = index.unwrap_or_else(|| panic!("no joint named {name}"));
        u8::try_from(index).expect("fewer than 256 joints")
    }

    /// Rest-pose world position of joint `index`.
    fn world(&self, index: usize) -> Vec3 {
        let joint = &self.joints[index];
        joint.parent.map_or(Vec3::ZERO, |p| self.world(p)) + joint.translation
    }

    /// Rest-pose world position of the joint called `name`.
    fn position(&self, name: &str) -> Vec3 {
        self.world(usize::from(self.joint(name)))
    }

    /// One glTF node per joint, with translation and children.
    fn nodes(&self) -> Vec<Value> {
        (0..self.joints.len())
            .map(|i| {
                let joint = &self.joints[i];
                let mut node = json!({ "name": joint.name });
                if joint.translation != Vec3::ZERO {
                    node["translation"] = json!(joint.translation.to_array().map(num));
                }
                let children: Vec<usize> = (0..self.joints.len())
                    .filter(|&c| self.joints[c].parent == Some(i))
                    .collect();
                if !children.is_empty() {
                    node["children"] = json!(children);
                }
                node
            })
            .collect()
    }
}

/// Hermite smoothstep of `x` from `edge0` (0) to `edge1` (1).
fn smoothstep(edge0: f32, edge1: f32, x: f32) -> f32 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Skinning influences of one vertex as (joint, weight) pairs summing to 1.
type Influences = Vec<(u8, f32)>;

/// Moves the fraction `amount` of a vertex's influence onto `joint`.
fn blend_into(influences: &mut Influences, joint: u8, amount: f32) {
    for (_, weight) in influences.iter_mut() {
        *weight *= 1.0 - amount;
    }
    influences.push((joint, amount));
}

/// Packs influences into glTF's four slots: merges duplicate joints, drops
/// negligible weights, keeps the four largest and renormalises so the f32
/// sum is 1. Unused slots are joint 0 with weight 0.
fn pack_influences(mut influences: Influences) -> ([u8; 4], [f32; 4]) {
    influences.sort_by_key(|&(joint, _)| joint);
    influences.dedup_by(|next, kept| {
        let same = next.0 == kept.0;
        if same {
            kept.1 += next.1;
        }
        same
    });
    influences.retain(|&(_, weight)| weight > MIN_WEIGHT);
    influences.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    influences.truncate(4);
    let total: f32 = influences.iter().map(|&(_, weight)| weight).sum();
    let (mut joints, mut weights) = ([0; 4], [0.0; 4]);
    for (slot, &(joint, weight)) in influences.iter().enumerate() {
        joints[slot] = joint;
        weights[slot] = weight / total;
    }
    weights[0] = 1.0 - weights[1..].iter().sum::<f32>();
    (joints, weights)
}

/// Bones laid end to end along a straight axis. Each bone owns the stretch
/// from its joint to the next one; ownership cross-fades with a smoothstep
/// band of the given half-width centred on each joint.
struct Chain {
    origin: Vec3,
    axis: Vec3,
    first: u8,
    /// (joint, its coordinate along the axis, band half-width).
    links: Vec<(u8, f32, f32)>,
}

impl Chain {
    /// A chain starting with bone `first`, then each `(joint, band)` in turn.
    fn new(
        skeleton: &Armature,
        origin: Vec3,
        axis: Vec3,
        first: &str,
        links: &[(&str, f32)],
    ) -> Self {
        let links = links
            .iter()
            .map(|&(name, band)| {
                (
                    skeleton.joint(name),
                    (skeleton.position(name) - origin).dot(axis),
                    band,
                )
            })
            .collect();
        Chain {
            origin,
            axis,
            first: skeleton.joint(first),
            links,
        }
    }

    /// Influences of the bones on a vertex at `p`.
    fn influences(&self, p: Vec3) -> Influences {
        let s = (p - self.origin).dot(self.axis);
        let (mut bone, mut owned) = (self.first, 1.0);
        let mut influences = Vec::with_capacity(self.links.len() + 1);
        for &(next, at, band) in &self.links {
            let handed_on = smoothstep(at - band, at + band, s);
            influences.push((bone, owned - handed_on));
            (bone, owned) = (next, handed_on);
        }
        influences.push((bone, owned));
        influences
    }
}

/// A closed surface swept along a straight axis: elliptic cross-sections
/// whose radii follow `profile`, closed by half-ellipsoid caps at both ends.
struct Tube<'a> {
    start: Vec3,
    axis: Vec3,
    /// Direction of the first cross-section radius (made orthogonal to `axis`).
    up: Vec3,
    length: f32,
    /// Keys `[s, radius along up, radius along axis × up]`, with `s` in metres
    /// from `start`; interpolated with a monotone cubic.
    profile: &'a [[f32; 3]],
    /// Depths of the start and end caps.
    caps: [f32; 2],
    segments: usize,
}

impl Tube<'_> {
    /// Cross-sections from the start pole to the end pole as
    /// `(s, radius along up, other radius)`; the poles have zero radii.
    fn rings(&self) -> Vec<(f32, f32, f32)> {
        let radii = |s: f32| {
            (
                monotone_cubic(self.profile, 1, s),
                monotone_cubic(self.profile, 2, s),
            )
        };
        let cap = |s: f32, depth: f32, direction: f32| {
            let (ru, rv) = radii(s);
            let n = ((depth * FRAC_PI_2 / RING_SPACING).ceil() as usize).max(3);
            (1..n).map(move |k| {
                let phi = k as f32 / n as f32 * FRAC_PI_2;
                (
                    s + direction * depth * phi.sin(),
                    ru * phi.cos(),
                    rv * phi.cos(),
                )
            })
        };
        let n = (self.length / RING_SPACING).ceil() as usize;
        let body = (0..=n).map(|i| {
            let s = self.length * i as f32 / n.max(1) as f32;
            let (ru, rv) = radii(s);
            (s, ru, rv)
        });
        let [start_cap, end_cap] = self.caps;
        let mut rings = vec![(-start_cap, 0.0, 0.0)];
        rings.extend(cap(0.0, start_cap, -1.0).rev());
        rings.extend(body);
        rings.extend(cap(self.length, end_cap, 1.0));
        rings.push((self.length + end_cap, 0.0, 0.0));
        rings
    }
}

/// Monotone (Fritsch–Butland) cubic interpolation of column `column` of
/// `keys` (sorted by column 0) at `s`, clamped to the end values.
fn monotone_cubic(keys: &[[f32; 3]], column: usize, s: f32) -> f32 {
    let last = keys.len() - 1;
    if s <= keys[0][0] || last == 0 {
        return keys[0][column];
    }
    if s >= keys[last][0] {
        return keys[last][column];
    }
    let slope = |k: usize| (keys[k + 1][column] - keys[k][column]) / (keys[k + 1][0] - keys[k][0]);
    let tangent = |k: usize| {
        if k == 0 || k == last {
            return 0.0;
        }
        let (before, after) = (slope(k - 1), slope(k));
        if before * after <= 0.0 {
            0.0
        } else {
            2.0 * before * after / (before + after)
        }
    };
    let k = keys
        .iter()
        .rposition(|key| key[0] <= s)
        .expect("s is past the first key");
    let h = keys[k + 1][0] - keys[k][0];
    let t = (s - keys[k][0]) / h;
    let (t2, t3) = (t * t, t * t * t);
    (2.0 * t3 - 3.0 * t2 + 1.0) * keys[k][column]
        + (t3 - 2.0 * t2 + t) * h * tangent(k)
        + (-2.0 * t3 + 3.0 * t2) * keys[k + 1][column]
        + (t3 - t2) * h * tangent(k + 1)
}

/// Vertex and index data of one mesh primitive.
#[derive(Default)]
struct Shape {
    positions: Vec<Vec3>,
    joints: Vec<[u8; 4]>,
    weights: Vec<[f32; 4]>,
    indices: Vec<u32>,
}

impl Shape {
    /// Adds a tube, skinning each vertex with `influences` of its position.
    fn add_tube(&mut self, tube: &Tube, influences: impl Fn(Vec3) -> Influences) {
        let axis = tube.axis.normalize();
        let u = (tube.up - axis * tube.up.dot(axis)).normalize();
        let v = axis.cross(u);
        let mut previous: Vec<u32> = Vec::new();
        for (s, ru, rv) in tube.rings() {
            let centre = tube.start + axis * s;
            let ring: Vec<u32> = if ru == 0.0 {
                vec![self.vertex(centre, &influences)]
            } else {
                (0..tube.segments)
                    .map(|j| {
                        let angle = TAU * j as f32 / tube.segments as f32;
                        let p = centre + u * (ru * angle.cos()) + v * (rv * angle.sin());
                        self.vertex(p, &influences)
                    })
                    .collect()
            };
            if !previous.is_empty() {
                self.stitch(&previous, &ring);
            }
            previous = ring;
        }
    }

    /// Adds a vertex at `p`; returns its index.
    fn vertex(&mut self, p: Vec3, influences: &impl Fn(Vec3) -> Influences) -> u32 {
        let (joints, weights) = pack_influences(influences(p));
        self.positions.push(p);
        self.joints.push(joints);
        self.weights.push(weights);
        u32::try_from(self.positions.len() - 1).expect("vertex count fits u32")
    }

    /// Joins two consecutive rings (`a` nearer the tube start) with triangles
    /// wound counter-clockwise seen from outside; either ring may be a pole.
    fn stitch(&mut self, a: &[u32], b: &[u32]) {
        for j in 0..a.len().max(b.len()) {
            let (a0, a1) = (a[j % a.len()], a[(j + 1) % a.len()]);
            let (b0, b1) = (b[j % b.len()], b[(j + 1) % b.len()]);
            if a.len() > 1 {
                self.indices.extend([a0, a1, b1]);
            }
            if b.len() > 1 {
                self.indices.extend([a0, b1, b0]);
            }
        }
    }

    /// Smooth unit normals: area-weighted sums of the adjacent face normals.
    fn normals(&self) -> Vec<Vec3> {
        let mut normals = vec![Vec3::ZERO; self.positions.len()];
        for tri in self.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| self.positions[tri[k] as usize]);
            let face = (b - a).cross(c - a);
            for &i in tri {
                normals[i as usize] += face;
            }
        }
        normals.into_iter().map(Vec3::normalize).collect()
    }

    /// Writes the vertex and index accessors; returns the glTF primitive.
    fn write(&self, bin: &mut BinBuilder, material: usize) -> Value {
        let positions: Vec<f32> = self.positions.iter().flat_map(|p| p.to_array()).collect();
        let normals: Vec<f32> = self.normals().iter().flat_map(|n| n.to_array()).collect();
        let weights: Vec<f32> = self.weights.concat();
        json!({
            "attributes": {
                "POSITION": bin.floats(&positions, "VEC3", Some(ARRAY_BUFFER), true),
                "NORMAL": bin.floats(&normals, "VEC3", Some(ARRAY_BUFFER), false),
                "JOINTS_0": bin.joints(&self.joints),
                "WEIGHTS_0": bin.floats(&weights, "VEC4", Some(ARRAY_BUFFER), false),
            },
            "indices": bin.indices(&self.indices),
            "material": material,
        })
    }
}

/// Torso with neck, arms and legs (material `Skin`).
fn body(skeleton: &Armature) -> Shape {
    let mut body = Shape::default();
    let spine_axis = Chain::new(
        skeleton,
        Vec3::ZERO,
        Vec3::Y,
        "hips",
        &[
            ("spine", 0.05),
            ("chest", 0.05),
            ("upper_chest", 0.05),
            ("neck", 0.03),
            ("head", 0.025),
        ],
    );
    let torso = Tube {
        start: Vec3::new(0.0, 0.86, 0.0),
        axis: Vec3::Y,
        up: Vec3::X,
        length: 0.76,
        profile: &[
            [0.00, 0.115, 0.09],
            [0.08, 0.155, 0.105],
            [0.20, 0.135, 0.09],
            [0.36, 0.15, 0.10],
            [0.50, 0.16, 0.095],
            [0.58, 0.13, 0.075],
            [0.64, 0.062, 0.057],
            [0.76, 0.052, 0.052],
        ],
        caps: [0.06, 0.03],
        segments: 24,
    };
    body.add_tube(&torso, |p| {
        let mut influences = spine_axis.influences(p);
        let side = if p.x >= 0.0 { Side::Left } else { Side::Right };
        let shoulder = smoothstep(0.06, 0.15, p.x.abs()) * smoothstep(1.32, 1.42, p.y);
        blend_into(
            &mut influences,
            skeleton.joint(&side.joint("shoulder")),
            shoulder,
        );
        let thigh = 0.5 * smoothstep(0.03, 0.10, p.x.abs()) * smoothstep(0.95, 0.84, p.y);
        blend_into(&mut influences, skeleton.joint(&side.joint("thigh")), thigh);
        influences
    });
    for side in Side::BOTH {
        let j = |bone: &str| side.joint(bone);
        let arm_start = side.mirror(Vec3::new(0.06, skeleton.position(&j("upper_arm")).y, 0.0));
        let arm_axis = side.mirror(Vec3::X);
        let arm = Chain::new(
            skeleton,
            arm_start,
            arm_axis,
            &j("shoulder"),
            &[
                (&j("upper_arm"), 0.05),
                (&j("forearm"), 0.04),
                (&j("hand"), 0.025),
            ],
        );
        let arm_tube = Tube {
            start: arm_start,
            axis: arm_axis,
            up: Vec3::Y,
            length: 0.66,
            profile: &[
                [0.00, 0.05, 0.05],
                [0.12, 0.058, 0.055],
                [0.22, 0.045, 0.045],
                [0.40, 0.036, 0.036],
                [0.47, 0.042, 0.04],
                [0.66, 0.026, 0.032],
            ],
            caps: [0.04, 0.025],
            segments: 16,
        };
        body.add_tube(&arm_tube, |p| arm.influences(p));

        let leg_start = Vec3::new(skeleton.position(&j("thigh")).x, 0.98, 0.0);
        let leg = Chain::new(
            skeleton,
            leg_start,
            Vec3::NEG_Y,
            "hips",
            &[(&j("thigh"), 0.06), (&j("shin"), 0.05), (&j("foot"), 0.03)],
        );
        let leg_tube = Tube {
            start: leg_start,
            axis: Vec3::NEG_Y,
            up: Vec3::X,
            length: 0.89,
            profile: &[
                [0.00, 0.068, 0.07],
                [0.12, 0.078, 0.08],
                [0.32, 0.063, 0.066],
                [0.46, 0.047, 0.05],
                [0.60, 0.05, 0.056],
                [0.83, 0.033, 0.035],
                [0.89, 0.031, 0.034],
            ],
            caps: [0.05, 0.035],
            segments: 16,
        };
        body.add_tube(&leg_tube, |p| leg.influences(p));
    }
    body
}

/// Head with nose, hands with thumbs, and feet (material `Accent`).
fn extremities(skeleton: &Armature) -> Shape {
    let mut parts = Shape::default();
    let head = skeleton.joint("head");
    let rigid = |joint: u8| move |_: Vec3| vec![(joint, 1.0)];
    let skull = Tube {
        start: Vec3::new(0.0, 1.695, 0.01),
        axis: Vec3::Y,
        up: Vec3::X,
        length: 0.0,
        profile: &[[0.0, 0.08, 0.10]],
        caps: [0.105, 0.105],
        segments: 24,
    };
    parts.add_tube(&skull, rigid(head));
    let nose = Tube {
        start: Vec3::new(0.0, 1.685, 0.10),
        axis: Vec3::Z,
        up: Vec3::Y,
        length: 0.015,
        profile: &[[0.0, 0.018, 0.016]],
        caps: [0.015, 0.02],
        segments: 12,
    };
    parts.add_tube(&nose, rigid(head));
    for side in Side::BOTH {
        let j = |bone: &str| side.joint(bone);
        let wrist = skeleton.position(&j("hand"));
        let hand_start = wrist - side.mirror(Vec3::new(0.02, 0.0, 0.0));
        let hand_axis = side.mirror(Vec3::X);
        let hand = Chain::new(
            skeleton,
            hand_start,
            hand_axis,
            &j("forearm"),
            &[(&j("hand"), 0.02), (&j("fingers"), 0.025)],
        );
        let palm = Tube {
            start: hand_start,
            axis: hand_axis,
            up: Vec3::Y,
            length: 0.15,
            profile: &[
                [0.00, 0.022, 0.032],
                [0.05, 0.024, 0.048],
                [0.11, 0.019, 0.047],
                [0.15, 0.014, 0.042],
            ],
            caps: [0.02, 0.04],
            segments: 16,
        };
        parts.add_tube(&palm, |p| hand.influences(p));
        let thumb = Tube {
            start: wrist + side.mirror(Vec3::new(0.03, -0.005, 0.04)),
            axis: side.mirror(Vec3::new(0.7, -0.2, 1.0)),
            up: Vec3::Y,
            length: 0.03,
            profile: &[[0.0, 0.013, 0.012]],
            caps: [0.013, 0.013],
            segments: 12,
        };
        parts.add_tube(&thumb, rigid(skeleton.joint(&j("hand"))));

        let heel = Vec3::new(skeleton.position(&j("foot")).x, 0.04, -0.03);
        let foot = Chain::new(skeleton, heel, Vec3::Z, &j("foot"), &[(&j("toe"), 0.02)]);
        let sole = Tube {
            start: heel,
            axis: Vec3::Z,
            up: Vec3::X,
            length: 0.17,
            // The vertical radius equals the axis height, so the sole is at y = 0.
            profile: &[
                [0.00, 0.038, 0.04],
                [0.08, 0.045, 0.04],
                [0.14, 0.048, 0.04],
                [0.17, 0.045, 0.04],
            ],
            caps: [0.035, 0.05],
            segments: 16,
        };
        parts.add_tube(&sole, |p| foot.influences(p));
    }
    parts
}

/// Keyframed values of one animated joint property.
enum Track {
    Rotation(Vec<Quat>),
    Translation(Vec<Vec3>),
}

/// Writes an animation whose channels all share the keyframe `times`.
fn animation(bin: &mut BinBuilder, name: &str, times: &[f32], tracks: &[(u8, Track)]) -> Value {
    let input = bin.floats(times, "SCALAR", None, true);
    let (samplers, channels): (Vec<Value>, Vec<Value>) = tracks
        .iter()
        .enumerate()
        .map(|(sampler, (joint, track))| {
            let (path, output) = match track {
                Track::Rotation(qs) => {
                    let values: Vec<f32> = qs.iter().flat_map(|q| q.to_array()).collect();
                    ("rotation", bin.floats(&values, "VEC4", None, false))
                }
                Track::Translation(ts) => {
                    let values: Vec<f32> = ts.iter().flat_map(|t| t.to_array()).collect();
                    ("translation", bin.floats(&values, "VEC3", None, false))
                }
            };
            (
                json!({ "input": input, "output": output, "interpolation": "LINEAR" }),
                json!({ "sampler": sampler, "target": { "node": joint, "path": path } }),
            )
        })
        .unzip();
    json!({ "name": name, "samplers": samplers, "channels": channels })
}

/// Rotations about `axis` by each angle in degrees.
fn turns(axis: Vec3, degrees: impl IntoIterator<Item = f32>) -> Track {
    Track::Rotation(
        degrees
            .into_iter()
            .map(|d| Quat::from_axis_angle(axis, d.to_radians()))
            .collect(),
    )
}

/// `Wave`: the left arm raised 60–65° with the forearm swinging 20–60° about Z.
fn wave(skeleton: &Armature, bin: &mut BinBuilder) -> Value {
    let times = [0.0, 0.25, 0.5, 0.75, 1.0];
    let tracks = [
        (
            skeleton.joint("upper_arm.L"),
            turns(Vec3::Z, [60.0, 65.0, 60.0, 65.0, 60.0]),
        ),
        (
            skeleton.joint("forearm.L"),
            turns(Vec3::Z, [20.0, 60.0, 20.0, 60.0, 20.0]),
        ),
    ];
    animation(bin, "Wave", &times, &tracks)
}

/// `Walk`: one stride per second, eight keys. The left thigh is forward at
/// t = 0 and back at t = 0.5; each knee bends during its swing; the hips are
/// lowest when the legs are spread and highest at mid-stance (t = 0.25, 0.75).
fn walk(skeleton: &Armature, bin: &mut BinBuilder) -> Value {
    const KEYS: usize = 8;
    let times: Vec<f32> = (0..=KEYS).map(|k| k as f32 / KEYS as f32).collect();
    // Phase of each key; the last key repeats the first so the loop is seamless.
    let phases = || (0..=KEYS).map(|k| TAU * (k % KEYS) as f32 / KEYS as f32);
    let swing = |side: f32| turns(Vec3::X, phases().map(move |p| -20.0 * side * p.cos()));
    let knee = |side: f32| {
        turns(
            Vec3::X,
            phases().map(move |p| 5.0 + 40.0 * (-side * p.sin()).max(0.0)),
        )
    };
    let hips = skeleton.joints[usize::from(skeleton.joint("hips"))].translation;
    let bob = phases()
        .map(|p| hips - Vec3::Y * (0.015 * (1.0 + (2.0 * p).cos())))
        .collect();
    let mut tracks = vec![(skeleton.joint("hips"), Track::Translation(bob))];
    for side in Side::BOTH {
        tracks.push((skeleton.joint(&side.joint("thigh")), swing(side.sign())));
        tracks.push((skeleton.joint(&side.joint("shin")), knee(side.sign())));
    }
    animation(bin, "Walk", &times, &tracks)
}

/// Accumulates the BIN chunk with its buffer views and accessors.
#[derive(Default)]
struct BinBuilder {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl BinBuilder {
    /// Appends a 4-byte aligned buffer view holding `data`.
    fn view(&mut self, data: &[u8], target: Option<u32>) -> usize {
        let mut view =
            json!({ "buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len() });
        if let Some(target) = target {
            view["target"] = json!(target);
        }
        self.bytes.extend_from_slice(data);
        self.bytes.resize(self.bytes.len().next_multiple_of(4), 0);
        self.views.push(view);
        self.views.len() - 1
    }

    /// Appends an accessor over a new buffer view.
    fn accessor(
        &mut self,
        data: &[u8],
        target: Option<u32>,
        component_type: u32,
        count: usize,
        kind: &str,
    ) -> Value {
        let view = self.view(data, target);
        json!({ "bufferView": view, "componentType": component_type, "count": count, "type": kind })
    }

    fn push(&mut self, accessor: Value) -> usize {
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    /// A float accessor of `kind` over flattened `data`, with exact `min`/`max` if `bounds`.
    fn floats(&mut self, data: &[f32], kind: &str, target: Option<u32>, bounds: bool) -> usize {
        let width = match kind {
            "SCALAR" => 1,
            "VEC3" => 3,
            "VEC4" => 4,
            "MAT4" => 16,
            _ => unreachable!("unsupported accessor type {kind}"),
        };
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        let mut accessor = self.accessor(&bytes, target, FLOAT, data.len() / width, kind);
        if bounds {
            let column = |c: usize| data.iter().skip(c).step_by(width).copied();
            let min: Vec<Value> = (0..width)
                .map(|c| num(column(c).fold(f32::INFINITY, f32::min)))
                .collect();
            let max: Vec<Value> = (0..width)
                .map(|c| num(column(c).fold(f32::NEG_INFINITY, f32::max)))
                .collect();
            accessor["min"] = json!(min);
            accessor["max"] = json!(max);
        }
        self.push(accessor)
    }

    /// A `JOINTS_0` accessor of unsigned bytes.
    fn joints(&mut self, data: &[[u8; 4]]) -> usize {
        let accessor = self.accessor(
            &data.concat(),
            Some(ARRAY_BUFFER),
            UNSIGNED_BYTE,
            data.len(),
            "VEC4",
        );
        self.push(accessor)
    }

    /// A triangle index accessor: unsigned shorts when they suffice.
    fn indices(&mut self, data: &[u32]) -> usize {
        // 65535 is excluded: it is the primitive restart value for shorts.
        let (bytes, component_type): (Vec<u8>, u32) =
            if data.iter().all(|&i| i < u32::from(u16::MAX)) {
                (
                    data.iter()
                        .flat_map(|&i| (i as u16).to_le_bytes())
                        .collect(),
                    UNSIGNED_SHORT,
                )
            } else {
                (
                    data.iter().flat_map(|i| i.to_le_bytes()).collect(),
                    UNSIGNED_INT,
                )
            };
        let accessor = self.accessor(
            &bytes,
            Some(ELEMENT_ARRAY_BUFFER),
            component_type,
            data.len(),
            "SCALAR",
        );
        self.push(accessor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A parsed GLB: the JSON chunk and the BIN chunk.
    struct Glb {
        json: Value,
        bin: Vec<u8>,
    }

    impl Glb {
        /// Parses `bytes`, checking the header, chunk types, lengths and padding.
        fn parse(bytes: &[u8]) -> Glb {
            let word =
                |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
            assert_eq!(&bytes[0..4], b"glTF");
            assert_eq!(word(4), 2, "GLB version");
            assert_eq!(word(8), bytes.len(), "total length");
            let json_len = word(12);
            assert_eq!(&bytes[16..20], b"JSON");
            let bin_at = 20 + json_len;
            let bin_len = word(bin_at);
            assert_eq!(&bytes[bin_at + 4..bin_at + 8], b"BIN\0");
            assert_eq!(bin_at + 8 + bin_len, bytes.len(), "BIN is the last chunk");
            assert!(
                json_len % 4 == 0 && bin_len % 4 == 0,
                "chunks are 4-byte aligned"
            );
            let json = serde_json::from_slice(&bytes[20..bin_at])
                .expect("JSON chunk parses, space padding included");
            Glb {
                json,
                bin: bytes[bin_at + 8..].to_vec(),
            }
        }

        /// The elements of accessor `index`, each as its components in f32.
        fn accessor(&self, index: &Value) -> Vec<Vec<f32>> {
            let accessor = &self.json["accessors"][index.as_u64().unwrap() as usize];
            let view = &self.json["bufferViews"][accessor["bufferView"].as_u64().unwrap() as usize];
            assert!(view.get("byteStride").is_none(), "tightly packed");
            let start = (view["byteOffset"].as_u64().unwrap()
                + accessor["byteOffset"].as_u64().unwrap_or(0)) as usize;
            let width = match accessor["type"].as_str().unwrap() {
                "SCALAR" => 1,
                "VEC3" => 3,
                "VEC4" => 4,
                "MAT4" => 16,
                other => panic!("unexpected accessor type {other}"),
            };
            let (size, read): (usize, fn(&[u8]) -> f32) =
                match accessor["componentType"].as_u64().unwrap() as u32 {
                    FLOAT => (4, |b| f32::from_le_bytes(b.try_into().unwrap())),
                    UNSIGNED_BYTE => (1, |b| f32::from(b[0])),
                    UNSIGNED_SHORT => (2, |b| f32::from(u16::from_le_bytes(b.try_into().unwrap()))),
                    UNSIGNED_INT => (4, |b| u32::from_le_bytes(b.try_into().unwrap()) as f32),
                    other => panic!("unexpected component type {other}"),
                };
            let count = accessor["count"].as_u64().unwrap() as usize;
            let end = view["byteOffset"].as_u64().unwrap() as usize
                + view["byteLength"].as_u64().unwrap() as usize;
            assert!(
                start + count * width * size <= end,
                "accessor {index} ends past its view ({end})"
            );
            (0..count)
                .map(|i| {
                    (0..width)
                        .map(|c| read(&self.bin[start + (i * width + c) * size..][..size]))
                        .collect()
                })
                .collect()
        }

        fn primitives(&self) -> &Vec<Value> {
            self.json["meshes"][0]["primitives"].as_array().unwrap()
        }
    }

    fn sample() -> Glb {
        Glb::parse(&humanoid_glb())
    }

    fn vec3(v: &[f32]) -> Vec3 {
        Vec3::from_slice(v)
    }

    #[test]
    fn the_committed_sample_is_what_the_generator_writes() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb");
        let committed = std::fs::read(path).unwrap();
        assert!(
            committed == humanoid_glb(),
            "samples/humanoid.glb is stale: run `cargo run -- sample -o samples/humanoid.glb`"
        );
    }

    #[test]
    fn output_is_deterministic_and_well_formed() {
        let bytes = humanoid_glb();
        assert_eq!(bytes, humanoid_glb(), "two calls give identical bytes");
        let glb = Glb::parse(&bytes);
        let json = &glb.json;
        assert_eq!(json["asset"]["version"], "2.0");
        assert_eq!(
            json["buffers"][0]["byteLength"].as_u64().unwrap() as usize,
            glb.bin.len()
        );
        let skin = &json["skins"][0];
        let joints = skin["joints"].as_array().unwrap();
        assert_eq!(joints.len(), 25);
        let names: Vec<&str> = joints
            .iter()
            .map(|j| {
                json["nodes"][j.as_u64().unwrap() as usize]["name"]
                    .as_str()
                    .unwrap()
            })
            .collect();
        for name in [
            "root",
            "hips",
            "upper_chest",
            "head",
            "fingers.L",
            "shoulder.R",
            "toe.L",
            "toe.R",
        ] {
            assert!(names.contains(&name), "joint {name} present");
        }
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), 25, "joint names are unique");
        assert_eq!(names[skin["skeleton"].as_u64().unwrap() as usize], "root");

        let animations = json["animations"].as_array().unwrap();
        let animation_names: Vec<&str> = animations
            .iter()
            .map(|a| a["name"].as_str().unwrap())
            .collect();
        assert_eq!(animation_names, ["Wave", "Walk"]);
        for animation in animations {
            for sampler in animation["samplers"].as_array().unwrap() {
                let times: Vec<f32> = glb.accessor(&sampler["input"]).concat();
                assert!(
                    times.windows(2).all(|w| w[0] < w[1]),
                    "times strictly increase"
                );
                assert_eq!((times[0], times[times.len() - 1]), (0.0, 1.0));
                let output = glb.accessor(&sampler["output"]);
                assert_eq!(output.len(), times.len());
                if output[0].len() == 4 {
                    for q in &output {
                        let length = Quat::from_slice(q).length();
                        assert!((length - 1.0).abs() < 1e-6, "{q:?} has length {length}");
                    }
                }
            }
        }
    }

    #[test]
    fn inverse_bind_matrices_invert_the_rest_pose() {
        let glb = sample();
        let nodes = glb.json["nodes"].as_array().unwrap();
        let mut parent = vec![None; nodes.len()];
        for (i, node) in nodes.iter().enumerate() {
            for child in node["children"].as_array().into_iter().flatten() {
                parent[child.as_u64().unwrap() as usize] = Some(i);
            }
        }
        let local = |i: usize| {
            let node = &nodes[i];
            let floats = |key: &str, default: &[f32]| -> Vec<f32> {
                node.get(key).map_or(default.to_vec(), |v| {
                    v.as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_f64().unwrap() as f32)
                        .collect()
                })
            };
            let (t, r, s) = (
                floats("translation", &[0.0; 3]),
                floats("rotation", &[0.0, 0.0, 0.0, 1.0]),
                floats("scale", &[1.0; 3]),
            );
            assert_eq!(r, [0.0, 0.0, 0.0, 1.0], "joints have no rest rotation");
            Mat4::from_scale_rotation_translation(vec3(&s), Quat::from_slice(&r), vec3(&t))
        };
        let global = |mut i: usize| {
            let mut m = local(i);
            while let Some(p) = parent[i] {
                m = local(p) * m;
                i = p;
            }
            m
        };
        let skin = &glb.json["skins"][0];
        let inverse_binds = glb.accessor(&skin["inverseBindMatrices"]);
        let joints = skin["joints"].as_array().unwrap();
        assert_eq!(inverse_binds.len(), joints.len());
        for (joint, ibm) in joints.iter().zip(&inverse_binds) {
            let product = global(joint.as_u64().unwrap() as usize) * Mat4::from_cols_slice(ibm);
            assert!(
                product.abs_diff_eq(Mat4::IDENTITY, 1e-6),
                "joint {joint}: {product}"
            );
        }
        let root = skin["skeleton"].as_u64().unwrap() as usize;
        assert_eq!(global(root), Mat4::IDENTITY, "root sits at the origin");
    }

    #[test]
    fn skin_weights_are_normalized_and_reference_joints() {
        let glb = sample();
        let joint_count = glb.json["skins"][0]["joints"].as_array().unwrap().len() as f32;
        let mut influenced = vec![false; joint_count as usize];
        for primitive in glb.primitives() {
            let joints = glb.accessor(&primitive["attributes"]["JOINTS_0"]);
            let weights = glb.accessor(&primitive["attributes"]["WEIGHTS_0"]);
            assert_eq!(joints.len(), weights.len());
            for (j, w) in joints.iter().zip(&weights) {
                let sum: f32 = w.iter().sum();
                assert!((sum - 1.0).abs() < 1e-6, "weights {w:?} sum to {sum}");
                for (&joint, &weight) in j.iter().zip(w) {
                    assert!(
                        (0.0..=1.0).contains(&weight),
                        "weight {weight} out of range"
                    );
                    assert!(joint < joint_count, "joint {joint} out of range");
                    if weight == 0.0 {
                        assert_eq!(joint, 0.0, "unused slots use joint 0");
                    } else {
                        influenced[joint as usize] = true;
                    }
                }
                let used: Vec<f32> = j
                    .iter()
                    .zip(w)
                    .filter(|(_, &w)| w > 0.0)
                    .map(|(&j, _)| j)
                    .collect();
                let mut unique = used.clone();
                unique.sort_by(f32::total_cmp);
                unique.dedup();
                assert_eq!(used.len(), unique.len(), "no joint twice in {j:?}");
            }
        }
        let unused: Vec<usize> = (0..influenced.len()).filter(|&i| !influenced[i]).collect();
        assert_eq!(unused, [0], "every joint but root deforms the mesh");
    }

    #[test]
    fn mesh_is_closed_outward_and_human_sized() {
        let glb = sample();
        let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for primitive in glb.primitives() {
            let attributes = &primitive["attributes"];
            let positions: Vec<Vec3> = glb
                .accessor(&attributes["POSITION"])
                .iter()
                .map(|p| vec3(p))
                .collect();
            let normals: Vec<Vec3> = glb
                .accessor(&attributes["NORMAL"])
                .iter()
                .map(|n| vec3(n))
                .collect();
            let indices: Vec<usize> = glb
                .accessor(&primitive["indices"])
                .concat()
                .iter()
                .map(|&i| i as usize)
                .collect();

            let accessor =
                &glb.json["accessors"][attributes["POSITION"].as_u64().unwrap() as usize];
            let bound = |key: &str| {
                vec3(
                    &accessor[key]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_f64().unwrap() as f32)
                        .collect::<Vec<_>>(),
                )
            };
            let (min, max) = positions
                .iter()
                .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(a, b), &p| {
                    (a.min(p), b.max(p))
                });
            assert_eq!(
                (bound("min"), bound("max")),
                (min, max),
                "POSITION bounds are exact"
            );
            (lo, hi) = (lo.min(min), hi.max(max));

            assert!(
                normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-5),
                "unit normals"
            );
            let mut volume = 0.0;
            for tri in indices.chunks_exact(3) {
                let [a, b, c] = [0, 1, 2].map(|k| positions[tri[k]]);
                let face = (b - a).cross(c - a);
                assert!(face.length() > 0.0, "no degenerate triangles");
                assert!(
                    face.dot(normals[tri[0]] + normals[tri[1]] + normals[tri[2]]) > 0.0,
                    "normals agree with winding"
                );
                volume += a.dot(b.cross(c)) / 6.0;
            }
            // Counter-clockwise winding seen from outside gives a positive volume.
            assert!(volume > 0.005, "enclosed volume {volume} m³");
        }
        assert!((1.75..1.85).contains(&hi.y), "height {}", hi.y);
        assert!(lo.y.abs() < 1e-4, "soles at y = 0, got {}", lo.y);
        assert!((lo.x + hi.x).abs() < 1e-4, "left/right symmetric");
        assert!(
            (1.7..1.9).contains(&(hi.x - lo.x)),
            "T-pose arm span {}",
            hi.x - lo.x
        );
    }
}
