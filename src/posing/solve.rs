//! The `ik` section resolved against a rig and solved: goals on joints, pins (the section's, or
//! the humanoid defaults' soft ones), stiffness, locks, limits (by joint, and the humanoid
//! preset), poles and stretch ranges, each error placed at its entry in the section.

use glam::Vec3;

use super::defaults::{facing_axes, humanoid_limits, is_humanoid, soft_pins, trunk_stiffness};
use super::error::PosingError;
use super::frame::CharacterFrame;
use super::lookup::Joints;
use super::outcome::{GoalOrigin, IkOutcome};
use crate::ik::{self, IkError, IkProblem, IkTarget, NodeRole, Workspace};
use crate::model::fk::forward_kinematics;
use crate::model::geometry::{character_size, posed_bounds_morphed};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rotation::world_rotation;
use crate::pose_file::{IkSection, Named};

/// Resolves `section` against the skin of `names` and solves it from `pose` (left solved).
/// Lengths are relative to the size of the character in `pose`.
pub(super) fn solve_section(
    names: &Joints,
    section: &IkSection,
    source: &str,
    pose: &mut Pose,
) -> Result<IkOutcome, PosingError> {
    if section.targets.is_empty() {
        return Err(PosingError::NoTargets {
            source_name: source.to_string(),
        });
    }
    let (rig, skin) = (names.rig, names.skin);
    let joint = |name: &str, location: &str| {
        names.find(name).map_err(|error| PosingError::Joint {
            source_name: source.to_string(),
            location: location.to_string(),
            error,
        })
    };
    let s = &rig.skeleton;
    let mut world = WorldTransforms::new(s);
    forward_kinematics(s, pose, &mut world);
    let frame = std::cell::OnceCell::new();
    let frame = || frame.get_or_init(|| CharacterFrame::new(rig, skin, names.map()));
    let mut targets = Vec::new();
    let mut goals = Vec::new();
    for t in &section.targets {
        // A file's target is an object (`ik.targets[0].joint`); an option names the joint itself.
        let location = if t.location.starts_with("ik.") {
            format!("{}.joint", t.location)
        } else {
            t.location.clone()
        };
        let node = joint(&t.joint, &location)?;
        let v = &t.value;
        targets.push(IkTarget {
            node,
            position: v.position,
            rotation: v.rotation,
            aim: v
                .aim
                .map(|a| a.to_aim(|| facing_axes(frame(), &world, node))),
            weight: v.weight,
            rotation_weight: v.rotation_weight,
            chain_length: v.chain_length.or(section.chain_length),
            stretch: v.stretch,
            soft: false,
        });
        goals.push(GoalOrigin {
            kind: "target",
            location: t.location.clone(),
        });
    }
    let humanoid = || is_humanoid(names.map());
    let natural = section.natural.unwrap_or(true) && humanoid();
    if natural {
        // A look-at within the neck's reach turns the head and neck, not the body.
        for t in targets.iter_mut().filter(|t| t.chain_length.is_none()) {
            if let Some(aim) = &t.aim {
                t.chain_length = look_at_chain(rig, skin, names.map(), &world, t.node, aim);
            }
        }
    }
    match &section.pins {
        Some(pins) => {
            for p in pins {
                let node = joint(&p.joint, &p.location)?;
                let m = &world.matrices[node];
                targets.push(IkTarget {
                    rotation: p.value.rotation.then(|| world_rotation(m)),
                    weight: p.value.weight,
                    chain_length: p.value.chain_length,
                    ..IkTarget::new(node, Vec3::from(m.translation))
                });
                goals.push(GoalOrigin {
                    kind: "pin",
                    location: p.location.clone(),
                });
            }
        }
        None if natural => {
            let nodes: Vec<usize> = targets.iter().map(|t| t.node).collect();
            for pin in soft_pins(rig, skin, names.map(), &nodes, &world) {
                targets.push(pin);
                goals.push(GoalOrigin {
                    kind: "soft pin",
                    location: "humanoid defaults".into(),
                });
            }
        }
        None => {}
    }
    let mut builder = IkProblem::builder(rig, skin)
        .root_translation(section.root_translation)
        .size(character_size(posed_bounds_morphed(
            rig,
            &world,
            &pose.morphs,
        )))
        .targets(targets);
    if natural {
        for (j, k) in trunk_stiffness(rig, skin, names.map()) {
            builder = builder.stiffness(j, k);
        }
    }
    for k in &section.stiffness {
        builder = builder.stiffness(joint(&k.joint, &k.location)?, k.value);
    }
    for l in &section.locked {
        builder = builder.lock(joint(&l.joint, &l.location)?);
    }
    if section.humanoid_limits {
        // Limits on a guessed joint would bend the wrong one: the whole map is needed.
        let gaps = names.map().gaps();
        if !gaps.is_empty() {
            return Err(PosingError::NotHumanoid {
                source_name: source.to_string(),
                gaps: gaps.message("--humanoid"),
            });
        }
        let mut rest = WorldTransforms::new(s);
        forward_kinematics(s, &Pose::rest(s), &mut rest);
        for (j, limit) in humanoid_limits(names.map(), frame(), &rest) {
            builder = builder.limit(j, limit);
        }
    }
    for l in &section.limits {
        builder = builder.limit(joint(&l.joint, &l.location)?, l.value);
    }
    for p in &section.poles {
        builder = builder.pole(joint(&p.joint, &p.location)?, p.value);
    }
    for st in &section.stretch {
        builder = builder.stretch(joint(&st.joint, &st.location)?, st.value);
    }
    let ik_error = |error: IkError| PosingError::Ik {
        source_name: source.to_string(),
        location: locate(section, &goals, names, &error),
        error,
    };
    let problem = builder.build().map_err(ik_error)?;
    let params = section.params();
    let mut ws = Workspace::new(s, &problem);
    let report = ik::solve(s, &problem, &params, pose, &mut ws).map_err(ik_error)?;
    Ok(IkOutcome {
        problem,
        params,
        skin,
        report,
        goals,
    })
}

/// The place in the section that an IK error is about.
fn locate(section: &IkSection, goals: &[GoalOrigin], names: &Joints, error: &IkError) -> String {
    let goal = |k: usize| goals.get(k).map(|g| g.location.clone());
    let found = match *error {
        IkError::NonFiniteTarget { target }
        | IkError::BadTargetRotation { target }
        | IkError::BadWeight { target, .. }
        | IkError::NoGoal { target }
        | IkError::BadAim { target, .. }
        | IkError::BadStretch {
            role: NodeRole::Target(target),
            ..
        }
        | IkError::NodeOutOfRange {
            role: NodeRole::Target(target),
            ..
        } => goal(target),
        IkError::BadStretch { node, .. } => named_in(&section.stretch, names, node),
        IkError::BadLimit { node, .. } => named_in(&section.limits, names, node),
        IkError::BadStiffness { node, .. } => named_in(&section.stiffness, names, node),
        IkError::BadPole { node, .. } => named_in(&section.poles, names, node),
        IkError::NoRoot { .. } => Some("ik.root_translation".into()),
        IkError::BadParameter { name, .. } => Some(IkSection::location_of_parameter(name)),
        IkError::Unsupported { .. } | IkError::NotTwoBone { .. } => Some("ik.solver".into()),
        _ => None,
    };
    found.unwrap_or_else(|| "ik".into())
}

/// The location of the entry of `list` that names `node`.
fn named_in<T>(list: &[Named<T>], names: &Joints, node: usize) -> Option<String> {
    list.iter()
        .find(|n| names.find(&n.joint) == Ok(node))
        .map(|n| n.location.clone())
}

/// How far a look-at may turn the head and neck alone before the upper body helps (the
/// humanoid limits' neck and head swings, 35° each).
const NECK_REACH_DEGREES: f32 = 70.0;

/// The chain a natural look-at of `node` moves: from it up to the neck when the goal lies
/// within [`NECK_REACH_DEGREES`] of where the node faces; `None` (the whole body, the trunk's
/// stiffness resisting) beyond, or for a node that is not the head, the neck, an eye or the jaw.
fn look_at_chain(
    rig: &crate::model::rig::Rig,
    skin: usize,
    map: &crate::humanoid::HumanoidMap,
    world: &WorldTransforms,
    node: usize,
    aim: &crate::ik::Aim,
) -> Option<usize> {
    use crate::humanoid::HumanBone as B;
    let bone = map.bone_of(node)?;
    if !matches!(bone, B::Head | B::Neck | B::LeftEye | B::RightEye | B::Jaw) {
        return None;
    }
    let neck = map.get(B::Neck).or_else(|| map.get(B::Head))?;
    let s = &rig.skeleton;
    if !s.is_ancestor_or_self(neck, node) {
        return None;
    }
    let m = &world.matrices[node];
    let facing = crate::model::rotation::unit_vec3(world_rotation(m) * aim.axis)?;
    let wanted = crate::model::rotation::unit_vec3(aim.at - Vec3::from(m.translation))?;
    if facing.angle_between(wanted).to_degrees() > NECK_REACH_DEGREES {
        return None;
    }
    let joints = &rig.skins[skin].joints;
    let mut count = 0;
    let mut j = Some(node);
    while let Some(a) = j {
        count += joints.contains(&a) as usize;
        if a == neck {
            break;
        }
        j = s.parent(a);
    }
    Some(count.max(1))
}
