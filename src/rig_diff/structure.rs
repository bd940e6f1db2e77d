//! Matched joints compared one by one: parent, local rest transform, where the joint stands in
//! the rest pose, inverse bind matrix.

use glam::{Affine3A, Quat, Vec3};

use super::matching::JointMatching;
use super::options::RigDiffOptions;
use super::report::{BindChange, JointMove, Reparented, RestChange, RigDiff};
use crate::humanoid::JointTree;
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;

/// Parents, rest transforms, rest world placements and inverse bind matrices of matched joints.
#[allow(clippy::too_many_arguments)]
pub(super) fn structure(
    a: &Rig,
    b: &Rig,
    ta: &JointTree,
    tb: &JointTree,
    m: &JointMatching,
    o: &RigDiffOptions,
    size: f32,
    diff: &mut RigDiff,
) {
    let rest_world = |r: &Rig| {
        let mut w = WorldTransforms::new(&r.skeleton);
        forward_kinematics(&r.skeleton, &Pose::rest(&r.skeleton), &mut w);
        w
    };
    let (wa, wb) = (rest_world(a), rest_world(b));
    let (sa, sb) = (&a.skins[o.skin_a], &b.skins[o.skin_b]);
    for &(i, j, _) in &m.pairs {
        let parent_a_in_b = ta.parents[i].map(|p| m.b_of(p));
        let moved = match (parent_a_in_b, tb.parents[j]) {
            (None, None) => false,
            (Some(pa), pb) => pa != pb,
            (None, Some(_)) => true,
        };
        if moved {
            diff.reparented.push(Reparented {
                joint: tb.names[j].clone(),
                from: ta.parents[i].map(|p| ta.names[p].clone()),
                to: tb.parents[j].map(|p| tb.names[p].clone()),
            });
        }
        let (ra, rb) = (a.skeleton.rest()[ta.ids[i]], b.skeleton.rest()[tb.ids[j]]);
        let translation = (ra.translation - rb.translation).length();
        let rotation_deg = angle_deg(ra.rotation, rb.rotation);
        let scale = (ra.scale - rb.scale).abs().max_element();
        if translation > o.position_tolerance * size
            || rotation_deg > o.angle_tolerance_deg
            || scale > o.linear_tolerance
        {
            diff.rest.push(RestChange {
                joint: tb.names[j].clone(),
                translation,
                rotation_deg,
                scale,
            });
        }
        let (_, qa, pa) = wa.matrices[ta.ids[i]].to_scale_rotation_translation();
        let (_, qb, pb) = wb.matrices[tb.ids[j]].to_scale_rotation_translation();
        let (distance, rotation_deg) = ((pa - pb).length(), angle_deg(qa, qb));
        if distance > o.position_tolerance * size || rotation_deg > o.angle_tolerance_deg {
            diff.moved.push(JointMove {
                joint: tb.names[j].clone(),
                distance,
                rotation_deg,
            });
        }
        let (ia, ib) = (sa.inverse_bind[i], sb.inverse_bind[j]);
        let linear = (ia.matrix3 - ib.matrix3)
            .to_cols_array()
            .iter()
            .fold(0.0f32, |x, v| x.max(v.abs()));
        let translation = (Vec3::from(ia.translation) - Vec3::from(ib.translation)).length();
        if linear > o.linear_tolerance || translation > o.position_tolerance * size {
            diff.bind.push(BindChange {
                joint: tb.names[j].clone(),
                linear,
                translation,
                bind_error_a: bind_error(&(wa.matrices[ta.ids[i]] * ia), size),
                bind_error_b: bind_error(&(wb.matrices[tb.ids[j]] * ib), size),
            });
        }
    }
    diff.moved.sort_by(|x, y| {
        y.distance
            .total_cmp(&x.distance)
            .then(y.rotation_deg.total_cmp(&x.rotation_deg))
            .then(x.joint.cmp(&y.joint))
    });
}

/// The angle between two rotations, in degrees. atan2 of the relative rotation's parts stays
/// exact near zero, where acos of a dot product rounds 1 − ε to a 0.04° angle.
fn angle_deg(a: Quat, b: Quat) -> f32 {
    let rel = a.normalize().inverse() * b.normalize();
    (2.0 * rel.xyz().length().atan2(rel.w.abs())).to_degrees()
}

fn bind_error(m: &Affine3A, size: f32) -> f32 {
    let linear = (m.matrix3 - glam::Mat3A::IDENTITY)
        .to_cols_array()
        .iter()
        .fold(0.0f32, |x, v| x.max(v.abs()));
    linear.max(m.translation.abs().max_element() / size)
}
