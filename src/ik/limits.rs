//! Joint limits (what they are, when they are valid) enforced by projection: after every step the local rotation is replaced by the
//! nearest rotation (in the limit's own coordinates) that satisfies the limit.
//!
//! Limits are relative to the rest rotation, R_local = R_rest·R_offset, so a limit reads the same
//! whatever the rig's bone-roll convention. Hinges keep only the twist about their axis; cones
//! use the swing–twist decomposition about their axis; Euler boxes clamp each angle (the
//! decomposition is unique away from the middle angle's ±90°).

use glam::{Quat, Vec3, Vec4};

use super::error::LimitProblem;
use crate::model::rotation::EulerOrder;

/// A joint limit, relative to the joint's rest rotation: R_local = R_rest·R_offset, with
/// R_offset constrained. Angles in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointLimit {
    /// One degree of freedom about `axis` (joint frame), angle in [min, max] radians.
    Hinge {
        /// Unit axis in the joint's frame.
        axis: Vec3,
        /// Smallest angle, radians.
        min: f32,
        /// Largest angle, radians.
        max: f32,
    },
    /// Swing of `axis` within a cone of `max_swing`, twist about `axis` in [twist_min, twist_max].
    Cone {
        /// Unit twist axis in the joint's frame (usually the bone direction).
        axis: Vec3,
        /// Largest swing angle, radians.
        max_swing: f32,
        /// Smallest twist, radians.
        twist_min: f32,
        /// Largest twist, radians.
        twist_max: f32,
    },
    /// Euler angles in `order` within a box (radians); an axis with min == max is fixed, so
    /// two free axes make a universal joint.
    Euler {
        /// Composition order (XYZ is Rx·Ry·Rz).
        order: EulerOrder,
        /// Smallest angle per axis x, y, z.
        min: Vec3,
        /// Largest angle per axis x, y, z.
        max: Vec3,
    },
}

/// How far an axis may be from unit length and still count as a unit axis.
const UNIT_AXIS_TOLERANCE: f32 = 1e-4;

impl JointLimit {
    /// Checks that axes are unit vectors and ranges finite and not empty.
    pub fn validate(&self) -> Result<(), LimitProblem> {
        let unit = |a: Vec3| a.is_finite() && (a.length() - 1.0).abs() <= UNIT_AXIS_TOLERANCE;
        let range = |lo: f32, hi: f32| lo.is_finite() && hi.is_finite() && lo <= hi;
        match *self {
            JointLimit::Hinge { axis, min, max } => {
                if !unit(axis) {
                    return Err(LimitProblem::AxisNotUnit);
                }
                if !range(min, max) {
                    return Err(LimitProblem::EmptyRange);
                }
            }
            JointLimit::Cone {
                axis,
                max_swing,
                twist_min,
                twist_max,
            } => {
                if !unit(axis) {
                    return Err(LimitProblem::AxisNotUnit);
                }
                if !(max_swing.is_finite() && max_swing >= 0.0) {
                    return Err(LimitProblem::BadCone);
                }
                if !range(twist_min, twist_max) {
                    return Err(LimitProblem::EmptyRange);
                }
            }
            JointLimit::Euler { min, max, .. } => {
                if !(0..3).all(|k| range(min[k], max[k])) {
                    return Err(LimitProblem::EmptyRange);
                }
            }
        }
        Ok(())
    }
}

/// Splits `q` into swing·twist with the twist about unit `axis`.
pub fn swing_twist(q: Quat, axis: Vec3) -> (Quat, Quat) {
    let v = Vec3::new(q.x, q.y, q.z);
    let p = axis * v.dot(axis);
    let twist = Quat::from_xyzw(p.x, p.y, p.z, q.w);
    let twist = if twist.length_squared() < 1e-12 {
        Quat::IDENTITY
    } else {
        twist.normalize()
    };
    (q * twist.inverse(), twist)
}

/// The signed angle of a twist quaternion about `axis`, in (−π, π].
pub fn twist_angle(twist: Quat, axis: Vec3) -> f32 {
    let s = Vec3::new(twist.x, twist.y, twist.z).dot(axis);
    let angle = 2.0 * s.atan2(twist.w);
    wrap(angle)
}

fn wrap(a: f32) -> f32 {
    let pi = std::f32::consts::PI;
    if a > pi {
        a - 2.0 * pi
    } else if a <= -pi {
        a + 2.0 * pi
    } else {
        a
    }
}

impl JointLimit {
    /// The nearest allowed offset rotation to `offset` (both relative to rest).
    pub fn project(&self, offset: Quat) -> Quat {
        match *self {
            JointLimit::Hinge { axis, min, max } => {
                let (_, twist) = swing_twist(offset, axis);
                Quat::from_axis_angle(axis, twist_angle(twist, axis).clamp(min, max))
            }
            JointLimit::Cone {
                axis,
                max_swing,
                twist_min,
                twist_max,
            } => {
                let (swing, twist) = swing_twist(offset, axis);
                let twist = Quat::from_axis_angle(
                    axis,
                    twist_angle(twist, axis).clamp(twist_min, twist_max),
                );
                let swing = if swing.w < 0.0 { -swing } else { swing };
                let angle = 2.0 * swing.w.clamp(-1.0, 1.0).acos();
                let swing = if angle > max_swing {
                    let v = Vec3::new(swing.x, swing.y, swing.z);
                    let dir = v.normalize_or_zero();
                    if dir == Vec3::ZERO {
                        Quat::IDENTITY
                    } else {
                        Quat::from_axis_angle(dir, max_swing)
                    }
                } else {
                    swing
                };
                swing * twist
            }
            JointLimit::Euler { order, min, max } => {
                order.to_quat(order.angles(offset).clamp(min, max))
            }
        }
    }

    /// Whether `offset` satisfies the limit within `eps` radians.
    pub fn holds(&self, offset: Quat, eps: f32) -> bool {
        let q = offset.normalize();
        let p = self.project(q).normalize();
        let p = if p.dot(q) < 0.0 { -p } else { p };
        // |q − p| = 2·sin(θ/4) for the angle θ between two unit rotations: unlike
        // |q·p| = cos(θ/2), it keeps its precision near θ = 0 (in f32 the cosine cannot tell
        // 1e-3 rad from nothing on a product of rotations that is 1e-7 off unit length).
        let chord = (Vec4::from(q) - Vec4::from(p)).length();
        4.0 * (0.5 * chord).min(1.0).asin() <= eps
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::assert_approx_eq;

    #[test]
    fn hinge_keeps_only_the_twist_and_clamps_it() {
        let l = JointLimit::Hinge {
            axis: Vec3::X,
            min: 0.0,
            max: 1.0,
        };
        let q = Quat::from_rotation_x(1.5) * Quat::from_rotation_y(0.3);
        let p = l.project(q);
        assert_approx_eq(
            p,
            Quat::from_rotation_x(1.0),
            3e-3,
            "clamped to the hinge's max",
        );
        let inside = Quat::from_rotation_x(0.4);
        assert_approx_eq(l.project(inside), inside, 3e-3, "inside the range");
    }

    #[test]
    fn cone_limits_swing_and_twist_separately() {
        let l = JointLimit::Cone {
            axis: Vec3::Y,
            max_swing: 0.5,
            twist_min: -0.2,
            twist_max: 0.2,
        };
        let q = Quat::from_rotation_z(1.2) * Quat::from_rotation_y(0.9);
        let p = l.project(q);
        let (swing, twist) = swing_twist(p, Vec3::Y);
        assert_approx_eq(twist_angle(twist, Vec3::Y), 0.2, 1e-5, "twist");
        assert_approx_eq(swing.angle_between(Quat::IDENTITY), 0.5, 1e-4, "swing");
        assert!(l.holds(p, 1e-4), "{p} is projected, so within the limit");
        assert!(!l.holds(q, 1e-4), "{q} is outside the limit");
    }

    #[test]
    fn holds_tells_small_violations_from_rounding() {
        let l = JointLimit::Hinge {
            axis: Vec3::X,
            min: 0.0,
            max: 1.0,
        };
        let inside = Quat::from_rotation_x(0.5) * Quat::from_rotation_y(1e-5);
        // 1e-7 off unit length, as a product of a few rotations is.
        let rounded = Quat::from_vec4(Vec4::from(inside) * (1.0 - 1e-7));
        assert!(l.holds(rounded, 1e-4), "20 µrad of swing is within 1e-4");
        let outside = Quat::from_rotation_x(0.5) * Quat::from_rotation_y(3e-4);
        assert!(!l.holds(outside, 1e-4), "0.3 mrad of swing is outside 1e-4");
        assert!(l.holds(outside, 4e-4));
    }

    #[test]
    fn euler_boxes_clamp_each_angle() {
        let l = JointLimit::Euler {
            order: EulerOrder::XYZ,
            min: Vec3::splat(-0.3),
            max: Vec3::splat(0.3),
        };
        let q = EulerOrder::XYZ.to_quat(Vec3::new(0.5, -0.1, -0.9));
        let a = EulerOrder::XYZ.angles(l.project(q));
        assert!((a - Vec3::new(0.3, -0.1, -0.3)).length() < 1e-5, "{a}");
    }
}
