//! A rotation as pose files write it: a quaternion, Euler angles in degrees with an order, or an
//! axis and an angle.

use glam::{Quat, Vec3};
use serde::Deserialize;

use super::error::RotationError;
use crate::model::rotation::EulerOrder;

/// The frame a joint edit's rotation is expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Frame {
    /// The joint's own frame: `rotate` composes on the right, R = R_base·ΔR (a DCC's pose mode);
    /// `set` replaces the local rotation. The default.
    #[default]
    Local,
    /// The parent's frame: `rotate` composes on the left, R = ΔR·R_base (turning about the
    /// parent's axes); `set` replaces the local rotation, as with `local`.
    Parent,
    /// World axes: `rotate` turns the joint's world rotation, Q' = ΔR·Q; `set` gives the joint
    /// the world rotation Q, R_local = Q_parent⁻¹·Q.
    World,
    /// The humanoid frame: the rotation from the rig's T-pose about the character's axes (X
    /// its left, Y up, Z front), the same on every rig; `rotate` and `set` alike.
    Humanoid,
}

impl Frame {
    /// Every frame, the default first.
    pub const ALL: [Frame; 4] = [Frame::Local, Frame::Parent, Frame::World, Frame::Humanoid];

    /// The name used in pose files.
    pub fn name(self) -> &'static str {
        match self {
            Frame::Local => "local",
            Frame::Parent => "parent",
            Frame::World => "world",
            Frame::Humanoid => "humanoid",
        }
    }
}

/// A rotation in one of three notations; exactly one must be given.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RotationSpec {
    /// Quaternion `[x, y, z, w]` (normalised on use).
    pub quat: Option<[f32; 4]>,
    /// Euler angles `[x, y, z]` in degrees.
    pub euler_deg: Option<[f32; 3]>,
    /// Euler order: "XYZ" (default) means R = Rx·Ry·Rz; any permutation of X, Y, Z.
    pub order: Option<String>,
    /// Rotation axis (normalised on use).
    pub axis: Option<[f32; 3]>,
    /// Angle about `axis`, in degrees.
    pub angle_deg: Option<f32>,
    /// For joint edits, the frame: "local" (default), "parent" or "world".
    pub frame: Option<String>,
}

impl RotationSpec {
    /// The rotation as a unit quaternion, or why it is not one.
    pub fn to_quat(&self) -> Result<Quat, RotationError> {
        let forms = [
            self.quat.is_some(),
            self.euler_deg.is_some(),
            self.axis.is_some() || self.angle_deg.is_some(),
        ];
        if forms.iter().filter(|&&f| f).count() != 1 {
            return Err(RotationError::Forms);
        }
        if self.order.is_some() && self.euler_deg.is_none() {
            return Err(RotationError::OrderAlone);
        }
        if let Some(q) = self.quat {
            return quaternion(q);
        }
        if let Some(e) = self.euler_deg {
            let order: EulerOrder = self.order.as_deref().unwrap_or("XYZ").parse()?;
            return euler_deg(e, order);
        }
        let (Some(axis), Some(angle)) = (self.axis, self.angle_deg) else {
            return Err(RotationError::AxisAlone);
        };
        let axis = crate::model::rotation::unit_vec3(Vec3::from(axis))
            .filter(|_| angle.is_finite())
            .ok_or(RotationError::AxisAngle)?;
        Ok(Quat::from_axis_angle(axis, angle.to_radians()))
    }
}

impl RotationSpec {
    /// The frame a joint edit gives (local when absent).
    pub fn frame(&self) -> Result<Frame, RotationError> {
        match self.frame.as_deref() {
            None => Ok(Frame::Local),
            Some(name) => Frame::ALL
                .into_iter()
                .find(|f| f.name() == name)
                .ok_or_else(|| RotationError::Frame(name.to_string())),
        }
    }

    /// The rotation of an IK goal, which has no frame (goals are world rotations).
    pub fn goal_quat(&self) -> Result<Quat, RotationError> {
        if self.frame.is_some() {
            return Err(RotationError::FrameNotHere);
        }
        self.to_quat()
    }
}

/// The unit quaternion of `[x, y, z, w]`, which must be finite and not zero.
pub fn quaternion(q: [f32; 4]) -> Result<Quat, RotationError> {
    crate::model::rotation::unit_quat(Quat::from_array(q)).ok_or(RotationError::Quaternion)
}

/// Euler angles `[x, y, z]` in degrees composed in `order` ("XYZ" gives R = Rx·Ry·Rz).
pub fn euler_deg(angles: [f32; 3], order: EulerOrder) -> Result<Quat, RotationError> {
    let v = Vec3::from(angles);
    if !v.is_finite() {
        return Err(RotationError::EulerAngle);
    }
    Ok(order.to_quat(v.map(f32::to_radians)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::assert_approx_eq;

    #[test]
    fn rotation_forms_are_exclusive_and_checked() {
        let both = RotationSpec {
            quat: Some([0.0, 0.0, 0.0, 1.0]),
            euler_deg: Some([0.0; 3]),
            ..Default::default()
        };
        assert_eq!(both.to_quat(), Err(RotationError::Forms));
        let zero = RotationSpec {
            quat: Some([0.0; 4]),
            ..Default::default()
        };
        assert_eq!(zero.to_quat(), Err(RotationError::Quaternion));
        let lone_order = RotationSpec {
            quat: Some([0.0, 0.0, 0.0, 1.0]),
            order: Some("XYZ".into()),
            ..Default::default()
        };
        assert_eq!(lone_order.to_quat(), Err(RotationError::OrderAlone));
        let bad_order = RotationSpec {
            euler_deg: Some([0.0; 3]),
            order: Some("XXY".into()),
            ..Default::default()
        };
        let e = bad_order.to_quat();
        assert!(matches!(e, Err(RotationError::Order(_))), "{e:?}");
        let nan = RotationSpec {
            euler_deg: Some([f32::NAN, 0.0, 0.0]),
            ..Default::default()
        };
        assert_eq!(nan.to_quat(), Err(RotationError::EulerAngle));
        let angle_alone = RotationSpec {
            angle_deg: Some(3.0),
            ..Default::default()
        };
        assert_eq!(angle_alone.to_quat(), Err(RotationError::AxisAlone));
        let zero_axis = RotationSpec {
            axis: Some([0.0; 3]),
            angle_deg: Some(3.0),
            ..Default::default()
        };
        assert_eq!(zero_axis.to_quat(), Err(RotationError::AxisAngle));
        let aa = RotationSpec {
            axis: Some([0.0, 2.0, 0.0]),
            angle_deg: Some(90.0),
            ..Default::default()
        };
        let expect = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
        assert_approx_eq(aa.to_quat().unwrap(), expect, 3e-3, "axis and angle");
    }

    #[test]
    fn euler_degrees_compose_in_the_given_order() {
        let q = euler_deg([30.0, 40.0, 50.0], EulerOrder::ZYX).unwrap();
        let expect = Quat::from_rotation_z(50f32.to_radians())
            * Quat::from_rotation_y(40f32.to_radians())
            * Quat::from_rotation_x(30f32.to_radians());
        assert_approx_eq(q, expect, 3e-3, "degrees composed in ZYX");
    }
}
