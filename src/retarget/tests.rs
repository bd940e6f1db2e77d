//! Retargeting keeps bone directions: between identical rigs, across rest poses (T to A),
//! across up axes, and from CMU mocap onto the sample.

use std::path::Path;

use glam::{Quat, Vec3};

use super::*;
use crate::model::skeleton::RawNode;
use crate::model::transform::Trs;

fn sample() -> crate::model::rig::Rig {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb");
    crate::gltf_io::load(&p).unwrap().rig
}

fn node(s: &Skeleton, name: &str) -> usize {
    (0..s.len()).find(|&i| s.name(i) == name).unwrap()
}

/// A copy of `s` whose raw nodes went through `edit` (source order kept).
fn edited(s: &Skeleton, edit: impl FnOnce(&mut Vec<RawNode>)) -> Skeleton {
    let mut raw = s.raw_nodes();
    edit(&mut raw);
    Skeleton::build(&raw).unwrap()
}

fn world(s: &Skeleton, pose: &Pose) -> WorldTransforms {
    let mut w = WorldTransforms::new(s);
    forward_kinematics(s, pose, &mut w);
    w
}

const LIMBS: &[(HumanBone, HumanBone)] = &[
    (HumanBone::LeftUpperArm, HumanBone::LeftLowerArm),
    (HumanBone::LeftLowerArm, HumanBone::LeftHand),
    (HumanBone::RightUpperArm, HumanBone::RightLowerArm),
    (HumanBone::RightLowerArm, HumanBone::RightHand),
    (HumanBone::LeftUpperLeg, HumanBone::LeftLowerLeg),
    (HumanBone::LeftLowerLeg, HumanBone::LeftFoot),
    (HumanBone::RightUpperLeg, HumanBone::RightLowerLeg),
    (HumanBone::RightLowerLeg, HumanBone::RightFoot),
];

/// The worst angle (degrees) between a limb bone's direction in the source (turned into target
/// axes by `frame`) and in the target; asserts every limb bone was compared.
fn worst_direction_error(
    src: (&Skeleton, &HumanoidMap, &Pose),
    tgt: (&Skeleton, &HumanoidMap, &Pose),
    frame: Quat,
) -> f32 {
    let (ws, wt) = (world(src.0, src.2), world(tgt.0, tgt.2));
    let dir = |w: &WorldTransforms, m: &HumanoidMap, a: HumanBone, b: HumanBone| {
        (Vec3::from(w.matrices[m.get(b).unwrap()].translation)
            - Vec3::from(w.matrices[m.get(a).unwrap()].translation))
        .normalize()
    };
    let mut worst = 0.0f32;
    let mut compared = 0;
    for &(a, b) in LIMBS {
        let ds = frame * dir(&ws, src.1, a, b);
        let dt = dir(&wt, tgt.1, a, b);
        worst = worst.max(ds.dot(dt).clamp(-1.0, 1.0).acos().to_degrees());
        compared += 1;
    }
    assert_eq!(compared, 8);
    worst
}

fn some_pose(s: &Skeleton) -> Pose {
    let mut pose = Pose::rest(s);
    let turns = [
        ("upper_arm.L", Vec3::new(0.3, 0.2, -0.9)),
        ("forearm.L", Vec3::new(0.0, -1.2, 0.0)),
        ("upper_arm.R", Vec3::new(-0.5, 0.0, 0.7)),
        ("thigh.L", Vec3::new(-0.8, 0.0, 0.1)),
        ("shin.L", Vec3::new(1.1, 0.0, 0.0)),
        ("thigh.R", Vec3::new(0.4, 0.3, 0.0)),
        ("spine", Vec3::new(0.1, 0.3, 0.0)),
        ("hips", Vec3::new(0.0, 0.6, 0.1)),
    ];
    for (name, v) in turns {
        let i = node(s, name);
        pose.locals[i].rotation *= Quat::from_scaled_axis(v);
    }
    let hips = node(s, "hips");
    pose.locals[hips].translation += Vec3::new(0.1, -0.05, 0.2);
    pose
}

#[test]
fn between_identical_rigs_the_pose_is_copied() {
    let rig = sample();
    let s = &rig.skeleton;
    let map = detect_map(s, &rig.skins[0].joints);
    let r = retargeter((s, &map), (s, &map));
    assert_eq!(r.frame(), Quat::IDENTITY);
    assert!((r.hip_scale() - 1.0).abs() < 1e-5);
    let pose = some_pose(s);
    let out = r.retarget(s, s, &pose).unwrap();
    let (wa, wb) = (world(s, &pose), world(s, &out));
    let mut compared = 0;
    for &n in &rig.skins[0].joints {
        let d = (Vec3::from(wa.matrices[n].translation) - Vec3::from(wb.matrices[n].translation))
            .length();
        assert!(d < 1e-4, "{}: {d}", s.name(n));
        compared += 1;
    }
    assert_eq!(compared, 25);
}

#[test]
fn a_t_pose_source_drives_an_a_pose_target_by_bone_direction() {
    let rig = sample();
    let s = &rig.skeleton;
    let map = detect_map(s, &rig.skins[0].joints);
    // The target rests in an A-pose, arms 45° down, and is 20% smaller.
    let target = edited(s, |raw| {
        for (name, sign) in [("upper_arm.L", -1.0f32), ("upper_arm.R", 1.0)] {
            let k = raw.iter().position(|r| r.name == name).unwrap();
            raw[k].rest.rotation = Quat::from_rotation_z(sign * 45f32.to_radians());
        }
        for r in raw.iter_mut() {
            r.rest.translation *= 0.8;
        }
    });
    let tmap = detect_map(
        &target,
        &rig.skins[0]
            .joints
            .iter()
            .map(|&n| target.from_source(s.source_index(n)))
            .collect::<Vec<_>>(),
    );
    let r = retargeter((s, &map), (&target, &tmap));
    assert!((r.hip_scale() - 0.8).abs() < 1e-3, "{}", r.hip_scale());
    for pose in [Pose::rest(s), some_pose(s)] {
        let out = r.retarget(s, &target, &pose).unwrap();
        let err = worst_direction_error((s, &map, &pose), (&target, &tmap, &out), r.frame());
        assert!(err < 0.05, "worst bone direction error {err}°");
    }
}

#[test]
fn a_z_up_source_is_turned_into_the_targets_y_up() {
    let rig = sample();
    let s = &rig.skeleton;
    let map = detect_map(s, &rig.skins[0].joints);
    // The source is the sample under a root that turns it Z-up (as Blender-native data is).
    let zup = edited(s, |raw| {
        let roots: Vec<usize> = (0..raw.len())
            .filter(|&i| !raw.iter().any(|r| r.children.contains(&i)))
            .collect();
        raw.push(RawNode {
            name: "Armature".into(),
            children: roots,
            rest: Trs {
                rotation: Quat::from_rotation_x(90f32.to_radians()),
                ..Trs::IDENTITY
            },
        });
    });
    let joints: Vec<usize> = rig.skins[0]
        .joints
        .iter()
        .map(|&n| zup.from_source(s.source_index(n)))
        .collect();
    let zmap = detect_map(&zup, &joints);
    let r = retargeter((&zup, &zmap), (s, &map));
    assert!(
        r.frame()
            .angle_between(Quat::from_rotation_x(-90f32.to_radians()))
            < 1e-4,
        "{:?}",
        r.frame()
    );
    let mut pose = Pose::rest(&zup);
    let src = some_pose(s);
    for i in 0..s.len() {
        pose.locals[zup.from_source(s.source_index(i))] = src.locals[i];
    }
    let out = r.retarget(&zup, s, &pose).unwrap();
    let err = worst_direction_error((&zup, &zmap, &pose), (s, &map, &out), r.frame());
    assert!(err < 0.05, "{err}°");
}

/// A retargeter from (skeleton, map) `source` to `target`, which must be valid.
fn retargeter(source: (&Skeleton, &HumanoidMap), target: (&Skeleton, &HumanoidMap)) -> Retargeter {
    Retargeter::new(
        Character {
            skeleton: source.0,
            map: source.1,
        },
        Character {
            skeleton: target.0,
            map: target.1,
        },
    )
    .unwrap()
}

/// CMU take 01_01, its skeleton and its detected humanoid map.
fn cmu_take() -> (crate::bvh::Bvh, crate::bvh::BvhSkeleton, HumanoidMap) {
    let bvh = crate::bvh::read(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bvh/01_01.bvh"),
    )
    .unwrap()
    .bvh;
    let bs = bvh.to_skeleton();
    let bmap = detect_map(&bs.skeleton, &bs.joint_nodes);
    (bvh, bs, bmap)
}

#[test]
fn cmu_mocap_drives_the_sample_within_three_degrees() {
    let rig = sample();
    let s = &rig.skeleton;
    let map = detect_map(s, &rig.skins[0].joints);
    let (bvh, bs, bmap) = cmu_take();
    let r = retargeter((&bs.skeleton, &bmap), (s, &map));
    assert_eq!(
        r.frame(),
        Quat::IDENTITY,
        "CMU and glTF are both Y-up, facing +Z"
    );
    let mut scratch = RetargetScratch::default();
    let mut out = Pose::rest(s);
    let mut worst = 0.0f32;
    let mut frames = 0;
    for f in (0..bvh.frame_count()).step_by(97) {
        let pose = bvh.pose(&bs, f).unwrap();
        r.retarget_into(&bs.skeleton, s, &pose, &mut scratch, &mut out)
            .unwrap();
        worst = worst.max(worst_direction_error(
            (&bs.skeleton, &bmap, &pose),
            (s, &map, &out),
            r.frame(),
        ));
        frames += 1;
    }
    assert!(frames >= 28);
    eprintln!("CMU 01_01 → sample, worst limb direction error over {frames} frames: {worst}°");
    assert!(worst < 3.0, "worst limb direction error {worst}°");
}

#[test]
fn cmu_mocap_drives_the_rigify_export_within_three_degrees() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/humanoid_basic.glb");
    let rig = crate::gltf_io::load(&p).unwrap().rig;
    let s = &rig.skeleton;
    let map = detect_map(s, &rig.skins[0].joints);
    let (bvh, bs, bmap) = cmu_take();
    let r = retargeter((&bs.skeleton, &bmap), (s, &map));
    let mut worst = 0.0f32;
    for f in (0..bvh.frame_count()).step_by(131) {
        let pose = bvh.pose(&bs, f).unwrap();
        let out = r.retarget(&bs.skeleton, s, &pose).unwrap();
        worst = worst.max(worst_direction_error(
            (&bs.skeleton, &bmap, &pose),
            (s, &map, &out),
            r.frame(),
        ));
    }
    assert!(worst < 3.0, "worst limb direction error {worst}°");
}

#[test]
fn a_retargeted_clip_samples_back_to_its_poses_and_holds_planted_feet() {
    use super::clip::{clip_from_poses, retarget_times, sample_times};
    use super::hold::hold_feet;
    use super::motion::{Motion, MotionFrames};
    let rig = sample();
    let s = &rig.skeleton;
    let map = detect_map(s, &rig.skins[0].joints);
    let (bvh, bs, bmap) = cmu_take();
    let source = Motion {
        skeleton: &bs.skeleton,
        map: &bmap,
        frames: MotionFrames::Bvh(&bvh, &bs),
    };
    let r = retargeter((&bs.skeleton, &bmap), (s, &map));
    // Two seconds at 60 fps.
    let times = sample_times(&source, Some((0.0, 2.0)), Some(60.0)).unwrap();
    assert_eq!(times.len(), 121);
    let mut poses = retarget_times(&r, &source, s, &times).unwrap();
    let report = hold_feet(
        &r,
        &source,
        &rig,
        0,
        &map,
        &times,
        &mut poses,
        &crate::ik::IkParams::default(),
    )
    .unwrap();
    assert!(
        !report.contacts.is_empty(),
        "the first seconds of 01_01 stand still"
    );
    assert!(report.worst_drift_after < 0.01, "{report:?}");
    assert!(
        report.worst_drift_after <= report.worst_drift_before + 1e-6,
        "{report:?}"
    );
    let clip = clip_from_poses("retargeted", s, map.get(HumanBone::Hips), &times, &poses);
    let mut sampled = Pose::rest(s);
    let mut compared = 0;
    for (k, &t) in times.iter().enumerate().step_by(7) {
        clip.sample_into(t - times[0], &mut sampled).unwrap();
        let (wa, wb) = (world(s, &poses[k]), world(s, &sampled));
        for n in 0..s.len() {
            let d = (Vec3::from(wa.matrices[n].translation)
                - Vec3::from(wb.matrices[n].translation))
            .length();
            assert!(d < 1e-5, "{} at {t}: {d}", s.name(n));
            compared += 1;
        }
    }
    assert!(compared > 400);
}

/// `s` with each named joint's rest (and everything below it) turned by a world rotation about
/// the joint.
fn turned(s: &Skeleton, turns: &[(&str, Quat)]) -> Skeleton {
    let w = world(s, &Pose::rest(s));
    edited(s, |raw| {
        for &(name, turn) in turns {
            let p = s.parent(node(s, name)).map_or(Quat::IDENTITY, |p| {
                crate::model::rotation::world_rotation(&w.matrices[p])
            });
            let k = raw.iter().position(|r| r.name == name).unwrap();
            raw[k].rest.rotation = (p.inverse() * turn * p * raw[k].rest.rotation).normalize();
        }
    })
}

/// The humanoid map of `edited`, a copy of `rig`'s skeleton.
fn map_of(edited: &Skeleton, rig: &crate::model::rig::Rig) -> HumanoidMap {
    let joints: Vec<usize> = rig.skins[0]
        .joints
        .iter()
        .map(|&n| edited.from_source(rig.skeleton.source_index(n)))
        .collect();
    detect_map(edited, &joints)
}

/// World rotations of every node of `s` in `pose`.
fn world_rotations(s: &Skeleton, pose: &Pose) -> Vec<Quat> {
    world(s, pose)
        .matrices
        .iter()
        .map(crate::model::rotation::world_rotation)
        .collect()
}

/// The pose of `s` whose limb bones have the world rotations `rotations` (by name), the rest
/// keeping their rest locals.
fn pose_with_world_rotations(s: &Skeleton, rotations: &[(usize, Quat)]) -> Pose {
    let mut pose = Pose::rest(s);
    let mut w = world_rotations(s, &pose);
    for i in 0..s.len() {
        let parent = s.parent(i).map_or(Quat::IDENTITY, |p| w[p]);
        w[i] = match rotations.iter().find(|(n, _)| *n == i) {
            Some(&(_, q)) => q,
            None => (parent * pose.locals[i].rotation).normalize(),
        };
        pose.locals[i].rotation = (parent.inverse() * w[i]).normalize();
    }
    pose
}

/// The angle between two rotations in degrees, precise near zero (`Quat::angle_between` takes
/// an `acos` that cannot tell less than about 0.03° from nothing in f32).
fn degrees_between(a: Quat, b: Quat) -> f32 {
    let d = (a * b.inverse()).normalize();
    2.0 * d.xyz().length().min(1.0).asin().to_degrees()
}

/// The limb bones the T-pose turns (upper and lower arms and legs; the sample's hands have no
/// fingers to point at).
const T_LIMBS: [HumanBone; 8] = [
    HumanBone::LeftUpperArm,
    HumanBone::LeftLowerArm,
    HumanBone::RightUpperArm,
    HumanBone::RightLowerArm,
    HumanBone::LeftUpperLeg,
    HumanBone::LeftLowerLeg,
    HumanBone::RightUpperLeg,
    HumanBone::RightLowerLeg,
];

#[test]
fn a_source_arm_40_degrees_from_the_t_is_40_degrees_from_the_t_on_an_a_pose_target() {
    let rig = sample();
    let s = &rig.skeleton;
    let map = detect_map(s, &rig.skins[0].joints);
    let deg = f32::to_radians;
    // The sample rests in a T (its left arm along +X, the character's left); the target is
    // the sample with its arms 45° down.
    let at = |w: &WorldTransforms, n: &str| Vec3::from(w.matrices[node(s, n)].translation);
    let rest = world(s, &Pose::rest(s));
    let arm = (at(&rest, "forearm.L") - at(&rest, "upper_arm.L")).normalize();
    assert!(arm.angle_between(Vec3::X) < deg(0.5), "{arm}");
    let target = turned(
        s,
        &[
            ("upper_arm.L", Quat::from_rotation_z(deg(-45.0))),
            ("upper_arm.R", Quat::from_rotation_z(deg(45.0))),
        ],
    );
    let tmap = map_of(&target, &rig);
    let r = retargeter((s, &map), (&target, &tmap));
    assert_eq!(r.frame(), Quat::IDENTITY);
    // The source's left arm lowered 40° from the T, about the character's front.
    let lower = Quat::from_rotation_z(deg(-40.0));
    let upper_arm = map.get(HumanBone::LeftUpperArm).unwrap();
    let rest_rotations = world_rotations(s, &Pose::rest(s));
    let pose = pose_with_world_rotations(s, &[(upper_arm, lower * rest_rotations[upper_arm])]);
    let out = r.retarget(s, &target, &pose).unwrap();
    let w = world(&target, &out);
    let at = |n: &str| Vec3::from(w.matrices[node(&target, n)].translation);
    let d = (at("forearm.L") - at("upper_arm.L")).normalize();
    let want = Vec3::new(deg(40.0).cos(), -deg(40.0).sin(), 0.0);
    assert!(
        d.angle_between(want) < deg(0.01),
        "the target's arm points {d}, {:.3}° from the T",
        d.angle_between(Vec3::X).to_degrees()
    );
    // In the humanoid frame (the target's T-pose, X left, Y up, Z front), its rotation is the
    // source's: 40° about Z.
    let t = world_rotations(&target, &tmap.t_pose(&target, Quat::IDENTITY));
    let b = tmap.get(HumanBone::LeftUpperArm).unwrap();
    let normalised = world_rotations(&target, &out)[b] * t[b].inverse();
    assert!(degrees_between(normalised, lower) < 0.01, "{normalised:?}");
}

#[test]
fn limbs_get_the_sources_humanoid_frame_rotations_whatever_the_two_rest_poses() {
    // Source arms rest 45° down and 20° forward, the target's 45° down beside the body: the
    // shortest arc between the two rests turns an arm about a different axis than going
    // through the T-pose does, so the bones' rolls would differ by the turns' spherical excess
    // (a few degrees) had retargeting not gone through the humanoid frame.
    let rig = sample();
    let s = &rig.skeleton;
    let deg = f32::to_radians;
    let a_pose = |side: f32, forward: f32| {
        Quat::from_rotation_y(-side * deg(forward)) * Quat::from_rotation_z(-side * deg(45.0))
    };
    let source = turned(
        s,
        &[
            ("upper_arm.L", a_pose(1.0, 20.0)),
            ("upper_arm.R", a_pose(-1.0, 20.0)),
        ],
    );
    let target = turned(
        s,
        &[
            ("upper_arm.L", a_pose(1.0, 0.0)),
            ("upper_arm.R", a_pose(-1.0, 0.0)),
        ],
    );
    let (smap, tmap) = (map_of(&source, &rig), map_of(&target, &rig));
    let r = retargeter((&source, &smap), (&target, &tmap));
    assert_eq!(r.frame(), Quat::IDENTITY);
    // Each limb turned from its T-pose by a rotation about the character's axes, twist
    // included.
    let turn = |x: f32, y: f32, z: f32| {
        Quat::from_euler(glam::EulerRot::XYZ, deg(x), deg(y), deg(z)).normalize()
    };
    let wanted = [
        turn(20.0, 10.0, -40.0),
        turn(40.0, -50.0, -30.0),
        turn(-15.0, 30.0, 60.0),
        turn(0.0, 70.0, 10.0),
        turn(-40.0, 5.0, 10.0),
        turn(-10.0, 20.0, 0.0),
        turn(25.0, -10.0, -5.0),
        turn(60.0, 0.0, 0.0),
    ];
    let st = world_rotations(&source, &smap.t_pose(&source, Quat::IDENTITY));
    let tt = world_rotations(&target, &tmap.t_pose(&target, Quat::IDENTITY));
    let rotations: Vec<(usize, Quat)> = T_LIMBS
        .iter()
        .zip(wanted)
        .map(|(&b, q)| {
            let n = smap.get(b).unwrap();
            (n, (q * st[n]).normalize())
        })
        .collect();
    let pose = pose_with_world_rotations(&source, &rotations);
    let out = r.retarget(&source, &target, &pose).unwrap();
    let w = world_rotations(&target, &out);
    for (&b, q) in T_LIMBS.iter().zip(wanted) {
        let n = tmap.get(b).unwrap();
        let got = (w[n] * tt[n].inverse()).normalize();
        let off = degrees_between(got, q);
        assert!(
            off < 0.01,
            "{}: {off:.3}° from the source's humanoid-frame rotation",
            b.name()
        );
    }
}
