//! Aim goals: where a node's aimed axis (and its up axis) stands against the point it aims at,
//! for the residuals, the convergence test, the reports, and the geometric solvers' last turn.

use glam::{Affine3A, Quat, Vec3};

use super::problem::Aim;
use crate::model::rotation::{rotation_arc, world_rotation};

/// Below this distance (× the size) from the point it aims at, a node has no direction to aim
/// in: the aim residual is zero.
const AIM_NEAR: f32 = 1e-6;

/// Where an aim stands: the aimed axis and the direction to the point, and for the up axis its
/// world direction and the goal for it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AimState {
    /// The aimed axis in world space, v = R·a.
    pub v: Vec3,
    /// The unit direction from the node to the point, d (v when the node is at the point).
    pub d: Vec3,
    /// Distance from the node to the point (0 when it is at the point).
    pub distance: f32,
    /// The up axis in world space, u = R·b.
    pub u: Vec3,
    /// World up made perpendicular to d, U⊥ (u when world up is parallel to d).
    pub up_goal: Vec3,
    /// |world up − (world up·d)d| (0 when parallel).
    pub up_across: f32,
}

impl AimState {
    /// The aim of `aim` on the node whose world transform is `m`; `size` scales "near".
    pub fn of(aim: &Aim, m: &Affine3A, size: f32) -> AimState {
        let r = world_rotation(m);
        let p = Vec3::from(m.translation);
        let v = r * aim.axis;
        let to = aim.at - p;
        let distance = to.length();
        let (d, distance) = if distance > AIM_NEAR * size {
            (to / distance, distance)
        } else {
            (v, 0.0)
        };
        let u = aim.up.map_or(Vec3::ZERO, |b| r * b);
        let across = aim.world_up - d * aim.world_up.dot(d);
        let length = across.length();
        // Without an up axis, or with world up along d, the roll has no goal: u is its own.
        let (up_goal, up_across) = if aim.up.is_some() && length > 1e-6 {
            (across / length, length)
        } else {
            (u, 0.0)
        };
        AimState {
            v,
            d,
            distance,
            u,
            up_goal,
            up_across,
        }
    }

    /// Angle between the aimed axis and the direction to the point, radians.
    pub fn axis_error(&self) -> f32 {
        angle(self.v, self.d)
    }

    /// Angle between the up axis and its goal, radians (0 without an up axis).
    pub fn up_error(&self) -> f32 {
        if self.u == Vec3::ZERO {
            0.0
        } else {
            angle(self.u, self.up_goal)
        }
    }
}

/// The angle between two vectors, radians, accurate for small angles too (atan2 of the cross
/// and dot products; acos of the dot product cannot resolve angles below about 0.02° in f32).
fn angle(a: Vec3, b: Vec3) -> f32 {
    a.cross(b).length().atan2(a.dot(b))
}

/// The world rotation, about the node's origin, that points its aimed axis at the aim's point
/// and then turns its up axis toward the up goal (the roll about the aimed direction).
pub(crate) fn aim_turn(aim: &Aim, m: &Affine3A, size: f32) -> Quat {
    let a = AimState::of(aim, m, size);
    let swing = rotation_arc(a.v, a.d);
    if aim.up.is_none() || a.up_across == 0.0 {
        return swing;
    }
    let u = swing * a.u;
    let (u, goal) = (u - a.d * u.dot(a.d), a.up_goal);
    let angle = a.d.dot(u.cross(goal)).atan2(u.dot(goal));
    Quat::from_axis_angle(a.d, angle) * swing
}
