//! Feet held in place by IK while the source's feet are planted (`--contacts feet`).
//!
//! Retargeting carries rotations, so a target whose legs are proportioned differently from the
//! source's slides its planted feet. For each contact found on the source
//! ([`super::contacts::detect_contacts`]), the target foot is given one fixed world position, the
//! mean of where plain retargeting put it during the contact, and every frame of the contact is
//! solved by IK so the foot sits there: the same damped-least-squares solver and regularisation
//! as `pose`, with only that leg's upper and lower leg free (the rest of the pose is the
//! retargeted one), and the foot's world rotation restored afterwards so it does not tilt. The
//! held height is grounded: it is moved up or down so the foot's lowest point (mesh vertices
//! moving with the foot) stands, on average over the contact, as high above its rest height as
//! the source's lowest foot joint stands above the source's floor, scaled (never below it), but
//! no lower than the leg reaches ([`REACH`]) from the hips let down by [`MAX_LOWERING`] (below).
//! The IK
//! weight is blended in over [`BLEND_SECONDS`] before the contact and out after it (smoothstep),
//! so the clip has no pop at the contact's start and end.
//!
//! Where the hip joint stands further from a held foot than the leg reaches (a target whose legs
//! are shorter for its hips than the source's, at the frames the source's leg is straight), the
//! hips are lowered, straight down, by what the leg lacks (at most [`MAX_LOWERING`] of the leg),
//! ramped in and out over the same [`BLEND_SECONDS`]: without it the straight leg left the foot
//! sliding by the shortfall (3.3 cm on a Biped rig under CMU 01_01), and moving the held position
//! instead made it float for the whole contact or land far from where the take put it.

use glam::{Quat, Vec3};
use serde::Serialize;

use super::contacts::{detect_contacts, Contact};
use super::ground::FootPoints;
use super::motion::Motion;
use super::Retargeter;
use crate::humanoid::{HumanBone, HumanoidMap, Side};
use crate::ik::{solve, IkError, IkParams, IkProblem, IkTarget, Workspace};
use crate::model::fk::forward_kinematics;
use crate::model::geometry::points_size;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;

/// The IK weight ramps in and out over this many seconds around each contact.
pub const BLEND_SECONDS: f32 = 0.1;

/// The hips are lowered by at most this fraction of the leg's length (upper plus lower leg) so a
/// held foot is within the leg's reach ([`REACH`]).
pub const MAX_LOWERING: f32 = 0.1;

/// A held foot is lowered towards the floor no further than this fraction of the leg's length
/// (upper plus lower leg) from the hip joint let down by [`MAX_LOWERING`], in every frame of its
/// contact: the IK does not move the hips, so a straight leg cannot reach lower. (Counting on the
/// lowering here keeps a straight-legged plant's foot on the floor: held from the hips where
/// retargeting put them, the feet of CMU 01_01's long stand floated 2.0-2.2% of the height above
/// it on nine of the twelve corpus rigs.)
pub const REACH: f32 = 0.995;

/// One held contact, as the report gives it.
#[derive(Debug, Clone, Serialize)]
pub struct HeldContact {
    /// Which foot.
    pub side: Side,
    /// First planted frame (index into the clip's keys).
    pub start: usize,
    /// Last planted frame.
    pub end: usize,
    /// The foot's held world position.
    pub position: [f32; 3],
    /// The largest distance of the target foot from the held position during the contact,
    /// before IK, in scene units.
    pub drift_before: f32,
    /// The same after IK.
    pub drift_after: f32,
}

/// What holding the contacts did.
#[derive(Debug, Clone, Serialize)]
pub struct ContactReport {
    /// The contacts, by foot then time.
    pub contacts: Vec<HeldContact>,
    /// Frames solved by IK.
    pub solved_frames: usize,
    /// The worst drift before IK over all contacts, relative to the target's size.
    pub worst_drift_before: f32,
    /// The worst drift after IK, relative to the target's size.
    pub worst_drift_after: f32,
    /// Frames whose hips were lowered so a held foot is within the leg's reach.
    pub lowered_frames: usize,
    /// The most the hips were lowered, relative to the target's size.
    pub worst_lowering: f32,
}

/// One target foot's plan: its leg's nodes and its contacts with their held positions.
struct FootPlan {
    foot: usize,
    upper: usize,
    lower: usize,
    /// How far the leg reaches from the hip joint ([`REACH`] of its length).
    reach: f32,
    /// Which of [`FootPoints`]' feet this is (0 left, 1 right).
    side: usize,
    held: Vec<(Contact, Vec3)>,
}

/// Detects the source's planted feet at `times` and holds the target's feet there in `poses`
/// (the retargeted poses at those times, changed in place).
#[allow(clippy::too_many_arguments)]
pub fn hold_feet(
    retargeter: &Retargeter,
    source: &Motion,
    target: &Rig,
    skin: usize,
    target_map: &HumanoidMap,
    times: &[f32],
    poses: &mut [Pose],
    params: &IkParams,
) -> Result<ContactReport, IkError> {
    let n = times.len().min(poses.len());
    let mut report = ContactReport {
        contacts: Vec::new(),
        solved_frames: 0,
        worst_drift_before: 0.0,
        worst_drift_after: 0.0,
        lowered_frames: 0,
        worst_lowering: 0.0,
    };
    if n < 2 {
        return Ok(report);
    }
    let frame_time = (times[n - 1] - times[0]) / (n - 1) as f32;
    let (up, up_target) = retargeter.up();
    // The source's feet, the lowest of each side's sole joints, at every time.
    let mut source_pose = Pose::rest(source.skeleton);
    let mut sw = WorldTransforms::new(source.skeleton);
    let rest_points: Vec<Vec3> = {
        forward_kinematics(source.skeleton, &Pose::rest(source.skeleton), &mut sw);
        source
            .map
            .iter()
            .map(|(_, node)| Vec3::from(sw.matrices[node].translation))
            .collect()
    };
    let source_size = points_size(&rest_points);
    let sides = [
        (
            Side::Left,
            HumanBone::LeftFoot,
            HumanBone::LeftUpperLeg,
            HumanBone::LeftLowerLeg,
        ),
        (
            Side::Right,
            HumanBone::RightFoot,
            HumanBone::RightUpperLeg,
            HumanBone::RightLowerLeg,
        ),
    ];
    let soles = &retargeter.source_soles;
    let mut lowest: Vec<Vec<Vec3>> = (0..2).map(|_| Vec::with_capacity(n)).collect();
    for &t in &times[..n] {
        source.pose_at(t, &mut source_pose);
        forward_kinematics(source.skeleton, &source_pose, &mut sw);
        for (k, nodes) in soles.iter().enumerate() {
            let point = nodes
                .iter()
                .map(|&i| Vec3::from(sw.matrices[i].translation))
                .min_by(|a, b| a.dot(up).total_cmp(&b.dot(up)))
                .unwrap_or(Vec3::ZERO);
            lowest[k].push(point);
        }
    }
    // Where the target's feet stand: a planted foot's lowest point goes where the source's
    // lowest foot joint is above its soles, scaled, above where it stands at rest.
    let feet = FootPoints::new(target, retargeter.target_feet, up_target);
    let feet_rest = feet.rest();
    let source_soles = retargeter.source_floor.sole_level();
    let scale = retargeter.hip_scale();
    let skeleton = &target.skeleton;
    let mut world = WorldTransforms::new(skeleton);
    let rest_world = {
        let mut w = WorldTransforms::new(skeleton);
        forward_kinematics(skeleton, &Pose::rest(skeleton), &mut w);
        w
    };
    let target_size = {
        forward_kinematics(skeleton, &Pose::rest(skeleton), &mut world);
        crate::model::geometry::character_size(crate::model::geometry::posed_bounds(target, &world))
    };
    // Per foot: its contacts, the held position of each, and the per-frame blend weight.
    let blend_frames = (BLEND_SECONDS / frame_time.max(f32::MIN_POSITIVE)).round() as usize;
    let mut plans: Vec<FootPlan> = Vec::new();
    for (k, &(side, foot, upper, lower)) in sides.iter().enumerate() {
        let (Some(foot_node), Some(upper_node), Some(lower_node)) = (
            target_map.get(foot),
            target_map.get(upper),
            target_map.get(lower),
        ) else {
            continue;
        };
        if source.map.get(foot).is_none() || soles[k].is_empty() {
            continue;
        }
        let contacts = detect_contacts(side, &lowest[k], up, source_size, frame_time);
        let mut held = Vec::new();
        let reach = {
            let rest = |n: usize| Vec3::from(rest_world.matrices[n].translation);
            REACH
                * ((rest(lower_node) - rest(upper_node)).length()
                    + (rest(foot_node) - rest(lower_node)).length())
        };
        let mut hips_track: Vec<Vec3> = Vec::new();
        for c in contacts {
            let (mut sum, mut lift) = (Vec3::ZERO, 0.0f32);
            hips_track.clear();
            for (f, p) in poses.iter().enumerate().take(c.end + 1).skip(c.start) {
                forward_kinematics(skeleton, p, &mut world);
                sum += Vec3::from(world.matrices[foot_node].translation);
                hips_track.push(Vec3::from(world.matrices[upper_node].translation));
                let want = feet_rest[k] + scale * (lowest[k][f].dot(up) - source_soles).max(0.0);
                let lift_f = want - feet.lowest(&world)[k];
                if lift_f.is_finite() {
                    lift += lift_f;
                }
            }
            let len = c.len() as f32;
            let mean = sum / len;
            let mut at = mean + up_target * (lift / len);
            // Lowered no further than the leg reaches from every frame's hip joint, once the
            // hips are let down by as much as they may be.
            if lift < 0.0 {
                let let_down = max_lowering(reach);
                let floor = hips_track
                    .iter()
                    .filter_map(|&hip| {
                        let d = at - hip;
                        let across = (d - up_target * d.dot(up_target)).length();
                        (across < reach).then(|| {
                            hip.dot(up_target) - let_down - (reach * reach - across * across).sqrt()
                        })
                    })
                    .fold(f32::NEG_INFINITY, f32::max)
                    .min(mean.dot(up_target));
                let h = at.dot(up_target);
                if h < floor {
                    at += up_target * (floor - h);
                }
            }
            held.push((c, at));
        }
        plans.push(FootPlan {
            foot: foot_node,
            upper: upper_node,
            lower: lower_node,
            reach,
            side: k,
            held,
        });
    }
    // Drift before IK.
    let drift =
        |poses: &[Pose], world: &mut WorldTransforms, foot: usize, c: &Contact, at: Vec3| {
            poses[c.start..=c.end.min(n - 1)]
                .iter()
                .map(|p| {
                    forward_kinematics(skeleton, p, world);
                    (Vec3::from(world.matrices[foot].translation) - at).length()
                })
                .fold(0.0f32, f32::max)
        };
    for plan in &plans {
        for (c, at) in &plan.held {
            let before = drift(poses, &mut world, plan.foot, c, *at);
            report.contacts.push(HeldContact {
                side: c.side,
                start: c.start,
                end: c.end,
                position: at.to_array(),
                drift_before: before,
                drift_after: before,
            });
        }
    }
    // Solve every frame some foot is (blended) held at.
    let weight_at = |c: &Contact, f: usize| -> f32 {
        if f >= c.start && f <= c.end {
            1.0
        } else if f < c.start && c.start - f <= blend_frames {
            smooth(1.0 - (c.start - f) as f32 / (blend_frames + 1) as f32)
        } else if f > c.end && f - c.end <= blend_frames {
            smooth(1.0 - (f - c.end) as f32 / (blend_frames + 1) as f32)
        } else {
            0.0
        }
    };
    // Each frame's goals: (plan, position, weight); the position, first the held one, becomes
    // the weight's blend from where retargeting put the foot to it.
    let mut goals: Vec<Vec<(usize, Vec3, f32)>> = vec![Vec::new(); n];
    // How far the hips must come down for every goal of the frame to be in reach.
    let mut lacking = vec![0.0f32; n];
    for (f, pose) in poses.iter().enumerate().take(n) {
        for (i, plan) in plans.iter().enumerate() {
            let best = plan
                .held
                .iter()
                .map(|(c, at)| (weight_at(c, f), *at))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((w, at)) = best.filter(|(w, _)| *w > 0.0) {
                goals[f].push((i, at, w));
            }
        }
        if goals[f].is_empty() {
            continue;
        }
        forward_kinematics(skeleton, pose, &mut world);
        let lowest_now = feet.lowest(&world);
        for g in goals[f].iter_mut() {
            let plan = &plans[g.0];
            let now = Vec3::from(world.matrices[plan.foot].translation);
            g.1 = now.lerp(g.1, g.2);
            if g.2 < 1.0 {
                // Eased towards a contact, the foot keeps the rotation retargeting gave it (a
                // landing's toes may point down): its goal is kept high enough that its lowest
                // point does not go under the floor.
                let above = lowest_now[plan.side] - feet_rest[plan.side];
                let floor = now.dot(up_target) - above;
                let h = g.1.dot(up_target);
                if above.is_finite() && h < floor {
                    g.1 += up_target * (floor - h);
                }
            }
            let hip = Vec3::from(world.matrices[plan.upper].translation);
            lacking[f] = lacking[f].max(lowering_needed(hip - g.1, up_target, plan.reach));
        }
    }
    let hips = target_map.get(HumanBone::Hips);
    let lowering = ramp(&lacking, blend_frames);
    for (f, pose) in poses.iter_mut().enumerate().take(n) {
        // The hips' easing in and out reaches frames beyond every contact's blend: those frames
        // are solved too, with both feet held where retargeting put them, or the ease is cut
        // short and the hips pop.
        let lowered = hips.is_some() && lowering[f] > 0.0;
        if goals[f].is_empty() && !lowered {
            continue;
        }
        forward_kinematics(skeleton, pose, &mut world);
        if lowered {
            // Lowering the hips moves no foot but the held ones: the others are held where
            // retargeting put them.
            for (i, plan) in plans.iter().enumerate() {
                if !goals[f].iter().any(|g| g.0 == i) {
                    let at = Vec3::from(world.matrices[plan.foot].translation);
                    goals[f].push((i, at, 1.0));
                }
            }
        }
        let foot_rotations: Vec<Quat> = goals[f]
            .iter()
            .map(|g| {
                world.matrices[plans[g.0].foot]
                    .to_scale_rotation_translation()
                    .1
            })
            .collect();
        if let (Some(h), true) = (hips, lowering[f] > 0.0) {
            let down = -up_target * lowering[f];
            let local = match skeleton.parent(h) {
                Some(p) => world.matrices[p]
                    .inverse()
                    .transform_vector3a(down.into())
                    .into(),
                None => down,
            };
            pose.locals[h].translation += local;
            report.lowered_frames += 1;
            report.worst_lowering = report.worst_lowering.max(lowering[f] / target_size);
        }
        let mut builder = IkProblem::builder(target, skin).size(target_size);
        let free: Vec<usize> = goals[f]
            .iter()
            .flat_map(|g| [plans[g.0].upper, plans[g.0].lower])
            .collect();
        for &node in &target.skins[skin].joints {
            if !free.contains(&node) {
                builder = builder.lock(node);
            }
        }
        for g in &goals[f] {
            builder = builder.target(IkTarget::new(plans[g.0].foot, g.1));
        }
        let problem = builder.build()?;
        let mut ws = Workspace::new(skeleton, &problem);
        solve(skeleton, &problem, params, pose, &mut ws)?;
        // The foot keeps the world rotation retargeting gave it.
        forward_kinematics(skeleton, pose, &mut world);
        for (g, q) in goals[f].iter().zip(&foot_rotations) {
            let foot = plans[g.0].foot;
            if let Some(p) = skeleton.parent(foot) {
                let parent = world.matrices[p].to_scale_rotation_translation().1;
                pose.locals[foot].rotation = (parent.inverse() * *q).normalize();
            }
        }
        report.solved_frames += 1;
    }
    let mut k = 0;
    for plan in &plans {
        for (c, at) in &plan.held {
            report.contacts[k].drift_after = drift(poses, &mut world, plan.foot, c, *at);
            k += 1;
        }
    }
    for c in &report.contacts {
        report.worst_drift_before = report.worst_drift_before.max(c.drift_before / target_size);
        report.worst_drift_after = report.worst_drift_after.max(c.drift_after / target_size);
    }
    Ok(report)
}

/// The most the hips may be let down, for a leg whose held positions are within `reach`
/// ([`REACH`] of the whole leg): [`MAX_LOWERING`] of the whole leg. The held positions' floor
/// and each frame's lowering both use it, so a position is never placed lower than the hips
/// may follow.
fn max_lowering(reach: f32) -> f32 {
    MAX_LOWERING * (reach / REACH)
}

/// How far the hip joint must come down (along `up`) for a foot at `hip - from_foot` to be within
/// `reach` of it: none when the whole leg (`reach / REACH`) reaches it already, at most
/// [`MAX_LOWERING`] of the leg otherwise.
fn lowering_needed(from_foot: Vec3, up: Vec3, reach: f32) -> f32 {
    let leg = reach / REACH;
    let cap = max_lowering(reach);
    if from_foot.length_squared() <= leg * leg {
        return 0.0;
    }
    let above = from_foot.dot(up);
    let across2 = (from_foot - up * above).length_squared();
    let lack = if across2 < reach * reach {
        above - (reach * reach - across2).sqrt()
    } else {
        cap
    };
    if lack.is_finite() {
        lack.clamp(0.0, cap)
    } else {
        0.0
    }
}

/// The smallest ramped envelope over `lacking`: at every frame at least what it lacks, eased in
/// over the `blend` frames before and out over those after each frame (smoothstep), so the hips
/// come down and up without a pop.
fn ramp(lacking: &[f32], blend: usize) -> Vec<f32> {
    let mut out = vec![0.0f32; lacking.len()];
    for (g, &d) in lacking.iter().enumerate() {
        if d <= 0.0 {
            continue;
        }
        let from = g.saturating_sub(blend);
        let to = (g + blend).min(lacking.len() - 1);
        for (f, o) in out.iter_mut().enumerate().take(to + 1).skip(from) {
            let w = smooth(1.0 - f.abs_diff(g) as f32 / (blend + 1) as f32);
            *o = o.max(d * w);
        }
    }
    out
}

fn smooth(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}
