//! A node's local transform as glTF stores it: translation, rotation, scale (T·R·S).

use glam::{Affine3A, Quat, Vec3};

/// Translation, rotation and scale, composed as T·R·S (glTF 2.0, section 3.5.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trs {
    /// Translation in the parent's frame.
    pub translation: Vec3,
    /// Unit quaternion rotation.
    pub rotation: Quat,
    /// Scale along the node's own axes.
    pub scale: Vec3,
}

impl Default for Trs {
    fn default() -> Self {
        Trs::IDENTITY
    }
}

impl Trs {
    /// The identity transform.
    pub const IDENTITY: Trs = Trs {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
        scale: Vec3::ONE,
    };

    /// The affine matrix `parent_from_local` = T·R·S.
    #[inline]
    pub fn to_affine(&self) -> Affine3A {
        Affine3A::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }

    /// Decomposes an affine matrix into T·R·S.
    ///
    /// Exact for matrices that are T·R·S (what the specification allows for nodes); a sheared
    /// matrix loses its shear. A degenerate (zero-scale) matrix keeps an identity rotation.
    pub fn from_affine(m: &Affine3A) -> Trs {
        let (scale, rotation, translation) = m.to_scale_rotation_translation();
        let rotation = if rotation.is_finite() && rotation.length_squared() > 0.0 {
            rotation.normalize()
        } else {
            Quat::IDENTITY
        };
        Trs {
            translation,
            rotation,
            scale,
        }
    }
}
