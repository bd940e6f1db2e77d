//! The `bench-ik` problem sets that need a humanoid map: the four limbs under the humanoid
//! limits, and single hand targets with the natural defaults (soft pins, stiffer trunk).

use super::defaults::{humanoid_limits, is_humanoid, soft_pins, trunk_stiffness};
use super::frame::CharacterFrame;
use crate::humanoid::{HumanBone, HumanoidMap};
use crate::ik::{BenchSpec, IkBenchmark, IkError, IkProblem};
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;

/// A humanoid problem set for `bench-ik`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HumanoidBench {
    /// Hands and feet (and the root, with root translation) under `"limits": "humanoid"`: the
    /// random poses keep to the limits, so every problem is reachable within them.
    Limits,
    /// One left-hand target where turning the left arm alone (shoulder to hand) puts it, with
    /// the natural defaults: soft pins on the other hand and the feet, stiffer trunk.
    Natural,
}

/// The problem set `kind` on skin `skin` of `rig` mapped by `map` (`root_translation` for
/// [`HumanoidBench::Limits`]; the natural problems keep the root); `None` when the map lacks the
/// hips, hands or feet.
pub fn humanoid_benchmark(
    rig: &Rig,
    skin: usize,
    map: &HumanoidMap,
    kind: HumanoidBench,
    root_translation: bool,
    count: usize,
    seed: u64,
) -> Result<Option<IkBenchmark>, IkError> {
    if !is_humanoid(map) {
        return Ok(None);
    }
    let s = &rig.skeleton;
    let mut rest = WorldTransforms::new(s);
    forward_kinematics(s, &Pose::rest(s), &mut rest);
    let bone = |b: HumanBone| map.get(b).expect("is_humanoid checked the limbs' ends");
    let hand = bone(HumanBone::LeftHand);
    // The left arm: the hand's ancestors up to the shoulder (or the upper arm).
    let top = map
        .get(HumanBone::LeftShoulder)
        .unwrap_or(bone(HumanBone::LeftUpperArm));
    let arm: Vec<usize> = std::iter::successors(s.parent(hand), |&j| {
        (j != top).then(|| s.parent(j)).flatten()
    })
    .collect();
    let spec = match kind {
        HumanoidBench::Limits => {
            let frame = CharacterFrame::new(rig, skin, map);
            let mut builder = IkProblem::builder(rig, skin).root_translation(root_translation);
            for (j, limit) in humanoid_limits(map, &frame, &rest) {
                builder = builder.limit(j, limit);
            }
            let effectors = [
                HumanBone::LeftHand,
                HumanBone::RightHand,
                HumanBone::LeftFoot,
                HumanBone::RightFoot,
            ];
            BenchSpec {
                base: builder.build()?,
                effectors: effectors.map(bone).to_vec(),
                moving: None,
                aim: false,
                shared: Vec::new(),
            }
        }
        HumanoidBench::Natural => {
            let mut builder = IkProblem::builder(rig, skin);
            for (j, k) in trunk_stiffness(rig, skin, map) {
                builder = builder.stiffness(j, k);
            }
            BenchSpec {
                base: builder.build()?,
                effectors: vec![hand],
                moving: Some(&arm),
                aim: false,
                shared: soft_pins(rig, skin, map, &[hand], &rest),
            }
        }
    };
    IkBenchmark::from_spec(rig, skin, spec, count, seed).map(Some)
}
