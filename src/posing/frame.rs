//! The character's own frame (left, up, forward) and its left/right joint pairs, from the rest
//! pose: what mirroring reflects across, what `--look-at` calls the front, and what the
//! humanoid limits call forward and back.
//!
//! Pairs come from the humanoid map (`leftHand` ↔ `rightHand`) and, for the joints it does not
//! map (helpers, props, breasts, heels), from the names (`breast.L` ↔ `breast.R`, by
//! [`crate::humanoid::mirror_name`]). The plane of symmetry's normal is the summed differences
//! of the pairs' rest positions (only its direction matters: a pose's changes are mirrored, and
//! the rest pose is symmetric already).

use glam::Vec3;

use crate::humanoid::{mirror_name, HumanBone, HumanoidMap};
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;

/// The character's frame and its mirror pairs on one skin.
#[derive(Debug, Clone)]
pub(crate) struct CharacterFrame {
    /// Unit direction of the character's left (the normal of the plane of symmetry).
    pub left: Vec3,
    /// Unit up direction (hips to head when mapped, else +Y), perpendicular to `left`.
    pub up: Vec3,
    /// Unit forward direction, `left × up` (glTF characters face +Z with their left at +X).
    pub forward: Vec3,
    /// Per skeleton node, its mirror partner (itself on the centre line, or when it has none).
    pub partner: Vec<usize>,
    /// Whether any left/right pair was found (without one there is no plane to mirror across).
    pub paired: bool,
}

impl CharacterFrame {
    /// The frame of skin `skin` of `rig` in its rest pose, with pairs from `map` and names.
    pub fn new(rig: &Rig, skin: usize, map: &HumanoidMap) -> CharacterFrame {
        let s = &rig.skeleton;
        let joints = &rig.skins[skin].joints;
        let mut partner: Vec<usize> = (0..s.len()).collect();
        for (bone, j) in map.iter() {
            if let Some(other) = map.get(bone.mirror()) {
                partner[j] = other;
            }
        }
        for &j in joints {
            if map.bone_of(j).is_some() {
                continue;
            }
            let Some(name) = mirror_name(s.name(j)) else {
                continue;
            };
            let mut found = joints.iter().copied().filter(|&k| s.name(k) == name);
            if let (Some(k), None) = (found.next(), found.next()) {
                partner[j] = k;
            }
        }
        // A pair must be mutual; anything else stays in place.
        for j in 0..s.len() {
            if partner[partner[j]] != j {
                partner[j] = j;
            }
        }
        let mut world = WorldTransforms::new(s);
        forward_kinematics(s, &Pose::rest(s), &mut world);
        let p = |j: usize| Vec3::from(world.matrices[j].translation);
        // The normal: the pairs' differences, left minus right for mapped bones; the other
        // pairs are oriented along those (or along the first pair when nothing is mapped).
        let pair_list: Vec<(usize, usize)> = (0..s.len())
            .filter(|&j| partner[j] > j)
            .map(|j| (j, partner[j]))
            .filter(|&(j, k)| (p(j) - p(k)).length_squared() > 1e-20)
            .collect();
        let mapped_left = |j: usize| {
            map.bone_of(j)
                .and_then(|b| b.side())
                .map(|side| side == crate::humanoid::Side::Left)
        };
        let mapped: Vec3 = pair_list
            .iter()
            .filter_map(|&(j, k)| {
                mapped_left(j).map(|left| if left { p(j) - p(k) } else { p(k) - p(j) })
            })
            .sum();
        let reference = if mapped != Vec3::ZERO {
            mapped
        } else {
            pair_list.first().map_or(Vec3::X, |&(j, k)| p(j) - p(k))
        };
        let mut sum = Vec3::ZERO;
        for &(j, k) in &pair_list {
            let d = p(j) - p(k);
            sum += if d.dot(reference) < 0.0 { -d } else { d };
        }
        let pairs = pair_list.len();
        let hips_to_head = match (map.get(HumanBone::Hips), map.get(HumanBone::Head)) {
            (Some(h), Some(t)) => (p(t) - p(h)).normalize_or_zero(),
            _ => Vec3::ZERO,
        };
        let up0 = if hips_to_head == Vec3::ZERO {
            Vec3::Y
        } else {
            hips_to_head
        };
        let left = if pairs > 0 {
            sum.normalize_or(Vec3::X)
        } else {
            Vec3::X
        };
        let up = (up0 - left * up0.dot(left)).normalize_or(Vec3::Y);
        CharacterFrame {
            left,
            up,
            forward: left.cross(up).normalize_or(Vec3::Z),
            partner,
            paired: pairs > 0,
        }
    }

    /// The reflection's linear part applied to a vector.
    pub fn reflect_vector(&self, v: Vec3) -> Vec3 {
        v - 2.0 * v.dot(self.left) * self.left
    }
}
