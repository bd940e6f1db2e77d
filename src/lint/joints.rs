//! Joints: rest scales that are not uniform or mirror, names used twice, joints outside the
//! skin's skeleton root, and bones of no length.

use std::collections::HashMap;

use super::context::SkinContext;
use super::finding::{Finding, Severity};

pub(super) const SCALE_NON_UNIFORM: &str = "joint-scale-non-uniform";
pub(super) const SCALE_NEGATIVE: &str = "joint-scale-negative";
pub(super) const DUPLICATE_NAME: &str = "joint-duplicate-name";
pub(super) const OUTSIDE_SKELETON: &str = "joint-outside-skeleton";
pub(super) const ZERO_LENGTH_BONE: &str = "bone-zero-length";

/// Scales whose largest and smallest axes differ by more than this (relative) are not uniform.
const UNIFORM: f32 = 1e-3;
/// A child joint closer than this × the height to its parent makes a bone of no length.
const ZERO_LENGTH: f32 = 1e-4;

/// Runs the joint checks on the skin's joints.
pub(super) fn check(ctx: &SkinContext, out: &mut Vec<Finding>) {
    scales(ctx, out);
    names(ctx, out);
    skeleton_root(ctx, out);
    zero_length(ctx, out);
}

/// `/nodes/N/scale`, or `/nodes/N/matrix` for a node that gives a matrix.
fn transform_path(ctx: &SkinContext, node: usize, trs: &str) -> String {
    let n = ctx.source(node);
    if ctx.file.node_has_matrix(n) {
        format!("/nodes/{n}/matrix")
    } else {
        format!("/nodes/{n}/{trs}")
    }
}

fn scales(ctx: &SkinContext, out: &mut Vec<Finding>) {
    for &node in &ctx.rig.skins[ctx.skin].joints {
        let s = ctx.rig.skeleton.rest()[node].scale;
        let a = s.abs();
        let json_path = transform_path(ctx, node, "scale");
        if s.x * s.y * s.z < 0.0 {
            out.push(Finding {
                code: SCALE_NEGATIVE,
                severity: Severity::Error,
                place: ctx.node_place(node),
                json_path,
                message: format!(
                    "the joint's rest scale ({:.4}, {:.4}, {:.4}) mirrors: the faces it skins turn inside out, and viewers differ in whether they flip their winding and normals back",
                    s.x, s.y, s.z
                ),
            });
        } else if a.max_element() > (1.0 + UNIFORM) * a.min_element() {
            out.push(Finding {
                code: SCALE_NON_UNIFORM,
                severity: Severity::Warning,
                place: ctx.node_place(node),
                json_path,
                message: format!(
                    "the joint's rest scale ({:.4}, {:.4}, {:.4}) is not uniform: rotating a child shears it, and retargeting and IK tools, which assume rotations, place children off",
                    s.x, s.y, s.z
                ),
            });
        }
    }
}

/// Every joint whose name another joint of the skin has too (which one was renamed is not
/// known, so each is named).
fn names(ctx: &SkinContext, out: &mut Vec<Finding>) {
    let joints = &ctx.rig.skins[ctx.skin].joints;
    let mut by_name: HashMap<&str, Vec<usize>> = HashMap::new();
    for &node in joints {
        let name = ctx.rig.skeleton.name(node);
        if !name.is_empty() {
            by_name.entry(name).or_default().push(node);
        }
    }
    for &node in joints {
        let name = ctx.rig.skeleton.name(node);
        let Some(same) = by_name.get(name).filter(|s| s.len() > 1) else {
            continue;
        };
        let others: Vec<String> = same
            .iter()
            .filter(|&&o| o != node)
            .map(|&o| ctx.source(o).to_string())
            .collect();
        out.push(Finding {
            code: DUPLICATE_NAME,
            severity: Severity::Warning,
            place: ctx.node_place(node),
            json_path: format!("/nodes/{}/name", ctx.source(node)),
            message: format!(
                "node {} of skin {} has the name {name:?} too: pose files, retargeting and engines that bind clips by name take one for the other",
                others.join(", node "),
                ctx.skin
            ),
        });
    }
}

fn skeleton_root(ctx: &SkinContext, out: &mut Vec<Finding>) {
    let s = &ctx.rig.skeleton;
    let joints = &ctx.rig.skins[ctx.skin].joints;
    let (json_path, root, outside): (String, String, Vec<usize>) =
        match ctx.file.skin_skeleton(ctx.skin) {
            Some(r) => {
                let root = s.from_source(r);
                (
                    format!("/skins/{}/skeleton", ctx.skin),
                    format!("the skin's skeleton root, node {r}"),
                    joints
                        .iter()
                        .copied()
                        .filter(|&j| !s.is_ancestor_or_self(root, j))
                        .collect(),
                )
            }
            None if ctx.rig.skins[ctx.skin].root.is_none() => {
                // No common root: the joints outside the first joint's tree.
                let mut top = joints[0];
                while let Some(p) = s.parent(top) {
                    top = p;
                }
                (
                    format!("/skins/{}/joints", ctx.skin),
                    format!(
                        "the tree of the skin's first joint (root node {})",
                        ctx.source(top)
                    ),
                    joints
                        .iter()
                        .copied()
                        .filter(|&j| !s.is_ancestor_or_self(top, j))
                        .collect(),
                )
            }
            None => return,
        };
    let Some(&first) = outside.first() else {
        return;
    };
    out.push(Finding {
        code: OUTSIDE_SKELETON,
        severity: Severity::Warning,
        place: ctx.node_place(first),
        json_path,
        message: format!(
            "{} of the skin's {} joints (first node {} {:?}) are not under {root}: tools that walk the skeleton from its root (importers building an armature, exporters) leave them out",
            outside.len(),
            joints.len(),
            ctx.source(first),
            s.name(first)
        ),
    });
}

/// Bones of no length: a joint whose only child joint sits at its position, and on a humanoid,
/// a mapped bone whose joint sits at its mapped parent bone's (a neck on the chest). A child that
/// branches off at its parent's position beside others (Rigify's pelvis bones at the hips) is
/// no bone of the parent.
fn zero_length(ctx: &SkinContext, out: &mut Vec<Finding>) {
    let mut pairs: Vec<(usize, usize)> = ctx
        .children
        .iter()
        .enumerate()
        .filter_map(|(k, c)| match c.as_slice() {
            [c] => Some((k, *c)),
            _ => None,
        })
        .collect();
    if let Some(map) = &ctx.map {
        for (bone, _) in map.iter() {
            // The nearest mapped humanoid ancestor.
            let mut up = bone.parent();
            while let Some(b) = up.filter(|b| map.get(*b).is_none()) {
                up = b.parent();
            }
            if let (Some(c), Some(k)) = (ctx.bone_joint(bone), up.and_then(|b| ctx.bone_joint(b))) {
                if !pairs.contains(&(k, c)) {
                    pairs.push((k, c));
                }
            }
        }
    }
    for (k, c) in pairs {
        let d = (ctx.joint_pos[c] - ctx.joint_pos[k]).length();
        if d >= ZERO_LENGTH * ctx.height {
            continue;
        }
        let (node, child) = (ctx.joint_node(k), ctx.joint_node(c));
        out.push(Finding {
            code: ZERO_LENGTH_BONE,
            severity: Severity::Warning,
            place: ctx.node_place(node),
            json_path: transform_path(ctx, child, "translation"),
            message: format!(
                "its child joint node {} {:?} sits at its position ({d:.2e} away): the bone between them has no length and no direction, so importers give it an arbitrary one and IK cannot bend at it",
                ctx.source(child),
                ctx.rig.skeleton.name(child),
            ),
        });
    }
}
