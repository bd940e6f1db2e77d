//! BVH channels (`Xposition` … `Zrotation`) and Euler rotation orders.
//!
//! A joint's rotation channels are applied in the order the file writes them, as intrinsic
//! rotations in degrees: `Zrotation Xrotation Yrotation` means R = Rz·Rx·Ry (the convention of
//! the BVH format, of CMU's data and of Blender's importer). [`RotationOrder`] names such an order
//! for the writer and maps it onto glam's intrinsic [`EulerRot`].

use std::fmt;
use std::str::FromStr;

use glam::{DQuat, EulerRot};

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The rotation by `degrees` about this axis (right-handed).
    pub fn rotation(self, degrees: f64) -> DQuat {
        let radians = degrees.to_radians();
        match self {
            Axis::X => DQuat::from_rotation_x(radians),
            Axis::Y => DQuat::from_rotation_y(radians),
            Axis::Z => DQuat::from_rotation_z(radians),
        }
    }
}

/// One channel of a joint's motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Translation along an axis, in the file's units.
    Position(Axis),
    /// Rotation about an axis, in degrees.
    Rotation(Axis),
}

impl Channel {
    /// The six channels in the order `Xposition Yposition Zposition Xrotation Yrotation
    /// Zrotation`.
    pub const ALL: [Channel; 6] = [
        Channel::Position(Axis::X),
        Channel::Position(Axis::Y),
        Channel::Position(Axis::Z),
        Channel::Rotation(Axis::X),
        Channel::Rotation(Axis::Y),
        Channel::Rotation(Axis::Z),
    ];

    /// The channel's name as BVH writes it (`Xposition`, …, `Zrotation`).
    pub fn name(self) -> &'static str {
        match self {
            Channel::Position(Axis::X) => "Xposition",
            Channel::Position(Axis::Y) => "Yposition",
            Channel::Position(Axis::Z) => "Zposition",
            Channel::Rotation(Axis::X) => "Xrotation",
            Channel::Rotation(Axis::Y) => "Yrotation",
            Channel::Rotation(Axis::Z) => "Zrotation",
        }
    }

    /// Reads a channel name, ignoring ASCII case.
    pub fn from_name(name: &str) -> Option<Channel> {
        Channel::ALL
            .into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(name))
    }
}

impl fmt::Display for Channel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for Channel {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// The order of a joint's three rotation channels, as written: `ZXY` is `Zrotation Xrotation
/// Yrotation`, R = Rz·Rx·Ry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum RotationOrder {
    /// R = Rx·Ry·Rz.
    XYZ,
    /// R = Rx·Rz·Ry.
    XZY,
    /// R = Ry·Rx·Rz.
    YXZ,
    /// R = Ry·Rz·Rx.
    YZX,
    /// R = Rz·Rx·Ry (CMU's convention, the writer's default).
    #[default]
    ZXY,
    /// R = Rz·Ry·Rx.
    ZYX,
}

impl RotationOrder {
    /// All six orders.
    pub const ALL: [RotationOrder; 6] = [
        RotationOrder::XYZ,
        RotationOrder::XZY,
        RotationOrder::YXZ,
        RotationOrder::YZX,
        RotationOrder::ZXY,
        RotationOrder::ZYX,
    ];

    /// The three axes in the order the channels are written.
    pub fn axes(self) -> [Axis; 3] {
        use Axis::*;
        match self {
            RotationOrder::XYZ => [X, Y, Z],
            RotationOrder::XZY => [X, Z, Y],
            RotationOrder::YXZ => [Y, X, Z],
            RotationOrder::YZX => [Y, Z, X],
            RotationOrder::ZXY => [Z, X, Y],
            RotationOrder::ZYX => [Z, Y, X],
        }
    }

    /// The order whose axes are `axes`, if they are three distinct axes.
    pub fn from_axes(axes: [Axis; 3]) -> Option<RotationOrder> {
        RotationOrder::ALL.into_iter().find(|o| o.axes() == axes)
    }

    /// glam's intrinsic Euler sequence with the same meaning: `from_euler(order.euler(), a, b,
    /// c)` equals the product of the three axis rotations in written order.
    pub fn euler(self) -> EulerRot {
        match self {
            RotationOrder::XYZ => EulerRot::XYZ,
            RotationOrder::XZY => EulerRot::XZY,
            RotationOrder::YXZ => EulerRot::YXZ,
            RotationOrder::YZX => EulerRot::YZX,
            RotationOrder::ZXY => EulerRot::ZXY,
            RotationOrder::ZYX => EulerRot::ZYX,
        }
    }

    /// The order's name, such as `ZXY`.
    pub fn name(self) -> &'static str {
        match self {
            RotationOrder::XYZ => "XYZ",
            RotationOrder::XZY => "XZY",
            RotationOrder::YXZ => "YXZ",
            RotationOrder::YZX => "YZX",
            RotationOrder::ZXY => "ZXY",
            RotationOrder::ZYX => "ZYX",
        }
    }
}

impl fmt::Display for RotationOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A rotation order name that is not one of the six.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown rotation order `{0}`: expected one of XYZ, XZY, YXZ, YZX, ZXY, ZYX")]
pub struct UnknownOrder(pub String);

impl FromStr for RotationOrder {
    type Err = UnknownOrder;

    /// Reads `ZXY` (any case).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        RotationOrder::ALL
            .into_iter()
            .find(|o| o.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| UnknownOrder(s.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channel_names_round_trip_in_any_case() {
        for c in Channel::ALL {
            assert_eq!(Channel::from_name(c.name()), Some(c));
            assert_eq!(Channel::from_name(&c.name().to_uppercase()), Some(c));
        }
        assert_eq!(Channel::from_name("Wrotation"), None);
    }

    #[test]
    fn glam_euler_matches_the_written_product() {
        let (a, b, c) = (37.0f64, -71.0, 123.0);
        for order in RotationOrder::ALL {
            let [p, q, r] = order.axes();
            let product = p.rotation(a) * q.rotation(b) * r.rotation(c);
            let glam = DQuat::from_euler(
                order.euler(),
                a.to_radians(),
                b.to_radians(),
                c.to_radians(),
            );
            assert!(product.dot(glam).abs() > 1.0 - 1e-12, "{order}");
            assert_eq!(RotationOrder::from_axes(order.axes()), Some(order));
            assert_eq!(order.name().parse::<RotationOrder>(), Ok(order));
        }
        assert!("ZZY".parse::<RotationOrder>().is_err());
    }
}
