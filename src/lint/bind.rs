//! The bind pose against the rest pose: each joint's matrix world·IBM at rest should be one and
//! the same transform (the identity, or the mesh's placement baked into every IBM alike); a
//! joint whose matrix differs moves the vertices it skins away from the mesh as modelled before
//! anything is posed. Viewers draw that deformed rest pose, while tools that rebuild the rest
//! pose from the inverse bind matrices (Blender's importer) show another one.

use glam::{Affine3A, Vec3};

use super::context::SkinContext;
use super::finding::{Finding, Severity};

pub(super) const BIND_NOT_REST: &str = "bind-pose-mismatch";

/// Joint matrices closer than this × the height (as a bound on how far they move any point
/// of the mesh apart) agree.
const AGREE: f32 = 1e-3;
/// A joint further than this × the height from where its parent's matrix takes it tears the
/// mesh visibly: an error.
const VISIBLE: f32 = 5e-3;
/// Joints tried as the reference matrix (spread over the skin): enough to find the one most
/// joints share, in time linear in the joints.
const CANDIDATES: usize = 64;

/// An upper bound on |(a − b)·p| for |p| ≤ `extent`.
fn apart(a: &Affine3A, b: &Affine3A, extent: f32) -> f32 {
    let m = a.matrix3 - b.matrix3;
    let norm =
        (m.x_axis.length_squared() + m.y_axis.length_squared() + m.z_axis.length_squared()).sqrt();
    Vec3::from(a.translation - b.translation).length() + norm * extent
}

/// Checks skin `ctx.skin`'s inverse bind matrices against its rest pose.
pub(super) fn check(ctx: &SkinContext, out: &mut Vec<Finding>) {
    let skin = &ctx.rig.skins[ctx.skin];
    let n = skin.joints.len();
    let matrices: Vec<Affine3A> = skin
        .joints
        .iter()
        .zip(&skin.inverse_bind)
        .map(|(&j, ibm)| ctx.rest.matrices[j] * *ibm)
        .collect();
    // Each joint's position in bind space, and the bind-space extent of joints and vertices.
    let origins: Vec<Option<Vec3>> = skin
        .inverse_bind
        .iter()
        .map(|ibm| {
            (ibm.matrix3.determinant().abs() > crate::model::pose::SINGULAR_DETERMINANT)
                .then(|| ibm.inverse().transform_point3(Vec3::ZERO))
        })
        .collect();
    let mut extent = origins
        .iter()
        .flatten()
        .map(|p| p.length())
        .fold(0.0f32, f32::max);
    for (mesh, _) in &ctx.meshes {
        for prim in &ctx.rig.meshes[*mesh].primitives {
            if prim.influences.is_some() {
                extent = prim
                    .positions
                    .iter()
                    .map(|p| p.length())
                    .fold(extent, f32::max);
            }
        }
    }
    let tolerance = AGREE * ctx.height;
    // The reference: the matrix the most joints share (the first such, among spread joints).
    let step = n.div_ceil(CANDIDATES).max(1);
    let reference = (0..n)
        .step_by(step)
        .map(|c| {
            let agree = matrices
                .iter()
                .filter(|m| apart(m, &matrices[c], extent) <= tolerance)
                .count();
            (agree, std::cmp::Reverse(c))
        })
        .max()
        .map_or(0, |(_, std::cmp::Reverse(c))| c);
    let m = matrices[reference];
    // How far each joint's matrix moves its own bind position, and the vertices it skins.
    let moved =
        |k: usize, p: Vec3| (matrices[k].transform_point3(p) - m.transform_point3(p)).length();
    let mut at_origin: Vec<f32> = (0..n)
        .map(|k| origins[k].map_or(0.0, |p| moved(k, p)))
        .collect();
    let mut on_vertices = vec![0.0f32; n];
    // Whether each joint skins any vertex.
    let mut skins = vec![false; n];
    // The most any vertex is drawn away from its bind shape, where.
    let (mut visible, mut vertex, mut accessor) = (0.0f32, 0usize, None);
    for (mesh, _) in &ctx.meshes {
        for (p, prim) in ctx.rig.meshes[*mesh].primitives.iter().enumerate() {
            let Some(infl) = &prim.influences else {
                continue;
            };
            for (v, &pos) in prim.positions.iter().enumerate() {
                let bind = m.transform_point3(pos);
                let mut drawn = Vec3::ZERO;
                let mut total = 0.0;
                for set in &infl.sets {
                    for (&j, &w) in set.joints[v].iter().zip(&set.weights[v]) {
                        let j = j as usize;
                        if w <= 0.0 || j >= n {
                            continue;
                        }
                        let q = matrices[j].transform_point3(pos);
                        on_vertices[j] = on_vertices[j].max((q - bind).length());
                        skins[j] = true;
                        drawn += w * q;
                        total += w;
                    }
                }
                if total <= 0.0 {
                    continue;
                }
                let d = (drawn / total - bind).length();
                if d > visible {
                    (visible, vertex) = (d, v);
                    accessor = prim
                        .influences
                        .as_ref()
                        .and_then(|_| ctx.file.weights_accessor(*mesh, p));
                }
            }
        }
    }
    // Joints that skin nothing count by their own position only.
    for (k, d) in at_origin.iter_mut().enumerate() {
        *d = d.max(on_vertices[k]);
    }
    let off: Vec<usize> = (0..n).filter(|&k| at_origin[k] > tolerance).collect();
    if off.is_empty() {
        return;
    }
    let json_path = match ctx.file.skin_inverse_binds(ctx.skin) {
        Some(_) => format!("/skins/{}/inverseBindMatrices", ctx.skin),
        None => format!("/skins/{}", ctx.skin),
    };
    let drawn = match accessor {
        Some(a) if visible > 0.0 => format!(
            "at rest the mesh is drawn up to {visible:.4} ({:.2}% of the height) from its bind shape (vertex {vertex} of accessor {a})",
            ctx.percent(visible)
        ),
        _ => "the joints off skin no vertex".to_string(),
    };
    // A rest pose that is a pose of the bind skeleton keeps every joint where its parent's
    // matrix takes the joint's bind position. A joint elsewhere tears the mesh between them,
    // visibly when both skin some of it.
    let edge: Vec<f32> = (0..n)
        .map(|k| match (ctx.parents[k], origins[k]) {
            (Some(p), Some(o)) => (ctx.joint_pos[k] - matrices[p].transform_point3(o)).length(),
            _ => 0.0,
        })
        .collect();
    let flagged = |k: usize| edge[k] > tolerance;
    let torn = (0..n).any(|k| {
        edge[k] > VISIBLE * ctx.height && skins[k] && ctx.parents[k].is_some_and(|p| skins[p])
    });
    if torn {
        // The joint that explains the most edges off: a wrong matrix puts its own edge and
        // its children's off, a joint moved at rest its own only (preferred on a tie, then the
        // topmost).
        let score = |k: usize| {
            usize::from(flagged(k)) + ctx.children[k].iter().filter(|&&c| flagged(c)).count()
        };
        let culprit = (0..n)
            .max_by_key(|&k| {
                (
                    score(k),
                    flagged(k),
                    std::cmp::Reverse(ctx.depths[k]),
                    std::cmp::Reverse(k),
                )
            })
            .expect("a torn skin has joints");
        let distance = ctx.children[culprit]
            .iter()
            .map(|&c| edge[c])
            .fold(edge[culprit], f32::max);
        let node = ctx.joint_node(culprit);
        out.push(Finding {
            code: BIND_NOT_REST,
            severity: Severity::Error,
            place: ctx.node_place(node),
            json_path,
            message: format!(
                "the inverse bind matrix of node {} {:?} does not fit its rest world transform, and not as a pose would: at rest a joint sits {distance:.4} ({:.2}% of the height) from where its parent's matrix takes its bind position, so the mesh is torn or stretched there ({} of {n} joints off the bind pose; {drawn})",
                ctx.source(node),
                ctx.rig.skeleton.name(node),
                ctx.percent(distance),
                off.len(),
            ),
        });
        return;
    }
    // A pose: the joint that moves the mesh most, and up from it to the topmost joint off
    // (where the pose bends).
    let most = (0..n).max_by(|&a, &b| on_vertices[a].total_cmp(&on_vertices[b]));
    let (mut worst, distance) = match most {
        Some(k) if on_vertices[k] > tolerance => (k, on_vertices[k]),
        _ => {
            let k = *off
                .iter()
                .max_by(|&&a, &&b| at_origin[a].total_cmp(&at_origin[b]))
                .expect("off is not empty");
            (k, at_origin[k])
        }
    };
    while let Some(p) = ctx.parents[worst].filter(|&p| at_origin[p] > tolerance) {
        worst = p;
    }
    let node = ctx.joint_node(worst);
    let (severity, effect) = if on_vertices[worst] > tolerance {
        (
            Severity::Warning,
            format!(
                "the rest pose is a pose of the bind pose, bent from node {} {:?} on, which moves what it skins up to {distance:.4} ({:.2}% of the height); {drawn}. Viewers draw the posed rest; tools that rebuild the rest pose from the inverse bind matrices (Blender's importer), and retargeting from the rest pose, start from another one",
                ctx.source(node),
                ctx.rig.skeleton.name(node),
                ctx.percent(distance)
            ),
        )
    } else {
        // Joints that skin nothing change nothing drawn.
        (
            Severity::Info,
            format!(
                "node {} {:?} is {distance:.4} ({:.2}% of the height) from its bind position, but no vertex moves with it, so nothing drawn changes",
                ctx.source(node),
                ctx.rig.skeleton.name(node),
                ctx.percent(distance)
            ),
        )
    };
    out.push(Finding {
        code: BIND_NOT_REST,
        severity,
        place: ctx.node_place(node),
        json_path,
        message: format!(
            "{} of {n} joints' inverse bind matrices do not invert their rest world transforms: {effect}",
            off.len()
        ),
    });
}
