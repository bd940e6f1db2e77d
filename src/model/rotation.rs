//! Rotation maths shared by pose files, posing and IK: Euler orders (parsed in one place),
//! rotation vectors (axis × angle), and the rotation part of a world transform.
//!
//! Euler angles are intrinsic Tait–Bryan angles: order `XYZ` means R = Rx·Ry·Rz, the course's
//! R_ix·R_iy·R_iz (applied to a vector, Z acts first). Angles are always given per axis
//! (x, y, z), whatever the order they are composed in.

use glam::{Affine3A, EulerRot, Quat, Vec3};

/// One of the six orders in which three Euler angles about X, Y and Z compose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EulerOrder {
    /// R = Rx·Ry·Rz.
    XYZ,
    /// R = Rx·Rz·Ry.
    XZY,
    /// R = Ry·Rx·Rz.
    YXZ,
    /// R = Ry·Rz·Rx.
    YZX,
    /// R = Rz·Rx·Ry.
    ZXY,
    /// R = Rz·Ry·Rx.
    ZYX,
}

/// A text that names no Euler order.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("Euler order {text:?} must be a permutation of XYZ (XYZ, XZY, YXZ, YZX, ZXY, ZYX)")]
pub struct EulerOrderError {
    /// The text as given.
    pub text: String,
}

impl EulerOrder {
    /// Every order, `XYZ` first.
    pub const ALL: [EulerOrder; 6] = [
        EulerOrder::XYZ,
        EulerOrder::XZY,
        EulerOrder::YXZ,
        EulerOrder::YZX,
        EulerOrder::ZXY,
        EulerOrder::ZYX,
    ];

    /// The order's name, such as `"XYZ"`.
    pub fn name(self) -> &'static str {
        match self {
            EulerOrder::XYZ => "XYZ",
            EulerOrder::XZY => "XZY",
            EulerOrder::YXZ => "YXZ",
            EulerOrder::YZX => "YZX",
            EulerOrder::ZXY => "ZXY",
            EulerOrder::ZYX => "ZYX",
        }
    }

    /// The axis indices (0 = x, 1 = y, 2 = z) in composition order.
    pub fn axes(self) -> [usize; 3] {
        match self {
            EulerOrder::XYZ => [0, 1, 2],
            EulerOrder::XZY => [0, 2, 1],
            EulerOrder::YXZ => [1, 0, 2],
            EulerOrder::YZX => [1, 2, 0],
            EulerOrder::ZXY => [2, 0, 1],
            EulerOrder::ZYX => [2, 1, 0],
        }
    }

    fn glam(self) -> EulerRot {
        match self {
            EulerOrder::XYZ => EulerRot::XYZ,
            EulerOrder::XZY => EulerRot::XZY,
            EulerOrder::YXZ => EulerRot::YXZ,
            EulerOrder::YZX => EulerRot::YZX,
            EulerOrder::ZXY => EulerRot::ZXY,
            EulerOrder::ZYX => EulerRot::ZYX,
        }
    }

    /// The rotation of angles `(x, y, z)` in radians composed in this order.
    pub fn to_quat(self, angles: Vec3) -> Quat {
        let unit = [Vec3::X, Vec3::Y, Vec3::Z];
        self.axes().iter().fold(Quat::IDENTITY, |q, &a| {
            q * Quat::from_axis_angle(unit[a], angles[a])
        })
    }

    /// The angles `(x, y, z)` in radians of `q` in this order (unique away from the middle
    /// angle's ±90°).
    pub fn angles(self, q: Quat) -> Vec3 {
        let (a, b, c) = q.to_euler(self.glam());
        let mut out = Vec3::ZERO;
        for (k, v) in self.axes().into_iter().zip([a, b, c]) {
            out[k] = v;
        }
        out
    }
}

impl std::str::FromStr for EulerOrder {
    type Err = EulerOrderError;

    /// Parses an order name, in either case (`"XYZ"`, `"zyx"`).
    fn from_str(text: &str) -> Result<EulerOrder, EulerOrderError> {
        EulerOrder::ALL
            .into_iter()
            .find(|o| o.name().eq_ignore_ascii_case(text))
            .ok_or_else(|| EulerOrderError {
                text: text.to_string(),
            })
    }
}

impl std::fmt::Display for EulerOrder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `q / |q|`, computed without overflow or underflow: the components are divided by the
/// largest of them before the norm is taken, so any finite, non-zero quaternion has a unit
/// one (a plain `normalize` turns a component above about 1.8e19 into NaN, and one below
/// about 1e-19 into a division by zero). `None` for zero or non-finite input.
pub fn unit_quat(q: Quat) -> Option<Quat> {
    // The common case exactly as glam computes it, so results stay bit for bit the same.
    if (1e-30..1e30).contains(&q.length_squared()) {
        return Some(q.normalize());
    }
    unit_vec4(glam::Vec4::from(q)).map(Quat::from_vec4)
}

/// `v / |v|` without overflow or underflow (see [`unit_quat`]); `None` for zero or
/// non-finite input.
pub fn unit_vec3(v: Vec3) -> Option<Vec3> {
    // The common case (with room to spare on both sides of f32's range) as glam computes it.
    if (1e-30..1e30).contains(&v.length_squared()) {
        return Some(v.normalize());
    }
    let m = v.abs().max_element();
    if !v.is_finite() || m == 0.0 {
        return None;
    }
    Some((v / m).normalize())
}

/// `v / |v|` for four components without overflow or underflow; `None` for zero or
/// non-finite input.
pub fn unit_vec4(v: glam::Vec4) -> Option<glam::Vec4> {
    if (1e-30..1e30).contains(&v.length_squared()) {
        return Some(v.normalize());
    }
    let m = v.abs().max_element();
    if !v.is_finite() || m == 0.0 {
        return None;
    }
    Some((v / m).normalize())
}

/// The rotation vector (axis × angle, angle in [0, π]) of a unit quaternion.
pub fn rotation_vector(q: Quat) -> Vec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = Vec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-8 {
        return v * 2.0;
    }
    v * (2.0 * s.atan2(q.w) / s)
}

/// The unit quaternion of a rotation vector.
pub fn from_rotation_vector(v: Vec3) -> Quat {
    let angle = v.length();
    if angle < 1e-12 {
        return Quat::from_xyzw(v.x * 0.5, v.y * 0.5, v.z * 0.5, 1.0).normalize();
    }
    Quat::from_axis_angle(v / angle, angle)
}

/// The shortest rotation that turns unit direction `from` onto unit direction `to`, exact down
/// to the smallest angles.
///
/// glam's `Quat::from_rotation_arc` returns the identity whenever the cosine of the angle is
/// within 2ε of one, that is below about 7e-4 rad: a metre-long bone can then never be turned
/// the last 0.7 mm onto its goal, which was the error floor of the geometric IK solvers. Here
/// q ∝ (from × to, 1 + from·to), whose half-angle form holds at any angle short of opposite
/// directions (turned by π about any axis across them, as glam does).
pub fn rotation_arc(from: Vec3, to: Vec3) -> Quat {
    let dot = from.dot(to);
    if dot < -1.0 + 2.0 * f32::EPSILON {
        return Quat::from_axis_angle(from.any_orthonormal_vector(), std::f32::consts::PI);
    }
    let c = from.cross(to);
    Quat::from_xyzw(c.x, c.y, c.z, 1.0 + dot).normalize()
}

/// The rotation part of a world transform, scale removed (identity when the matrix is
/// degenerate).
pub fn world_rotation(m: &Affine3A) -> Quat {
    let (_, r, _) = m.to_scale_rotation_translation();
    if r.is_finite() {
        r.normalize()
    } else {
        Quat::IDENTITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_quaternions_and_vectors_survive_huge_and_tiny_components() {
        for scale in [1.0f32, 1e-30, 1e-37, 1e19, 1e30, 5e37] {
            let q = unit_quat(Quat::from_xyzw(3.0 * scale, 0.0, 4.0 * scale, 0.0)).unwrap();
            assert!((q.length() - 1.0).abs() < 1e-6, "{scale}: {q:?}");
            assert!(
                (q.x - 0.6).abs() < 1e-6 && (q.z - 0.8).abs() < 1e-6,
                "{scale}: {q:?}"
            );
            let v = unit_vec3(Vec3::new(0.0, -scale, scale)).unwrap();
            assert!(
                (v - Vec3::new(0.0, -1.0, 1.0) / 2f32.sqrt()).length() < 1e-6,
                "{scale}"
            );
        }
        assert_eq!(unit_quat(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)), None);
        assert_eq!(unit_vec3(Vec3::new(f32::INFINITY, 0.0, 0.0)), None);
        assert_eq!(unit_vec3(Vec3::new(f32::NAN, 1.0, 0.0)), None);
        // A plain normalisation overflows where these do not.
        let plain = Quat::from_xyzw(2e19, 0.0, 0.0, 1.0).normalize();
        assert!(
            !plain.is_finite() || (plain.length() - 1.0).abs() > 0.5,
            "{plain:?}"
        );
        let safe = unit_quat(Quat::from_xyzw(2e19, 0.0, 0.0, 1.0)).unwrap();
        assert!(safe.x == 1.0 && safe.w.abs() < 1e-18, "{safe:?}");
    }
    use crate::approx::assert_approx_eq;

    #[test]
    fn rotation_arc_turns_by_the_smallest_angles_too() {
        let from = Vec3::new(0.3, 0.9, -0.2).normalize();
        let axis = from.any_orthonormal_vector();
        for angle in [1e-5f32, 1e-4, 7e-4, 0.3, 2.0, 2.8] {
            let to = Quat::from_axis_angle(axis, angle) * from;
            let q = rotation_arc(from, to);
            // Within a few ulps of the angle, and onto `to`.
            let turned = rotation_vector(q).length();
            assert!(
                (turned - angle).abs() <= 1e-3 * angle + 1e-7,
                "angle {angle}: turned by {turned}"
            );
            assert!(
                (q * from - to).length() <= 1e-6,
                "angle {angle}: misses `to`"
            );
        }
        // Opposite directions: a half turn about an axis across them.
        let q = rotation_arc(from, -from);
        assert!((q * from + from).length() <= 1e-6);
    }

    #[test]
    fn xyz_is_rx_ry_rz_and_every_order_round_trips() {
        let v = Vec3::new(30f32, 40.0, 50.0).map(f32::to_radians);
        let expect =
            Quat::from_rotation_x(v.x) * Quat::from_rotation_y(v.y) * Quat::from_rotation_z(v.z);
        assert_approx_eq(EulerOrder::XYZ.to_quat(v), expect, 3e-3, "XYZ is Rx·Ry·Rz");
        let zyx =
            Quat::from_rotation_z(v.z) * Quat::from_rotation_y(v.y) * Quat::from_rotation_x(v.x);
        assert_approx_eq(EulerOrder::ZYX.to_quat(v), zyx, 3e-3, "ZYX is Rz·Ry·Rx");
        for order in EulerOrder::ALL {
            let back = order.angles(order.to_quat(v));
            assert_approx_eq(back, v, 1e-5, format!("{order} round trip"));
            assert_eq!(order.name().parse::<EulerOrder>(), Ok(order));
        }
    }

    #[test]
    fn order_names_parse_in_either_case_and_others_are_refused() {
        assert_eq!("zyx".parse::<EulerOrder>(), Ok(EulerOrder::ZYX));
        for bad in ["XXY", "XY", "XYZW", "", "abc"] {
            let e = bad.parse::<EulerOrder>().unwrap_err();
            assert_eq!(e.text, bad);
            assert!(e.to_string().contains("permutation of XYZ"), "{e}");
        }
    }

    #[test]
    fn rotation_vectors_round_trip() {
        for v in [
            Vec3::new(0.1, -0.2, 0.3),
            Vec3::new(2.0, 1.0, -0.5),
            Vec3::ZERO,
            Vec3::new(1e-9, 0.0, 0.0),
        ] {
            let back = rotation_vector(from_rotation_vector(v));
            assert_approx_eq(back, v, 1e-5, "rotation vector round trip");
        }
    }
}
