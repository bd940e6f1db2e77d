//! Each kind of change, planted in a copy of a real rig, is found and named; an equivalent copy
//! is equal.

use std::path::Path;

use glam::{Affine3A, Vec3};

use super::matching::MatchedBy;
use super::*;
use crate::model::pose::Pose;
use crate::model::skeleton::{RawNode, Skeleton};

fn load(name: &str) -> Rig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
    crate::gltf_io::load(&path).unwrap().rig
}

fn humanoid() -> Rig {
    load("tests/fixtures/models/humanoid_basic.glb")
}

/// Rebuilds `rig`'s skeleton after `edit` changed its raw nodes (in source order), keeping
/// skins and instances pointing at the same source nodes.
fn rebuild(rig: &mut Rig, edit: impl FnOnce(&mut Vec<RawNode>)) {
    let s = &rig.skeleton;
    let mut raw = s.raw_nodes();
    edit(&mut raw);
    let new = Skeleton::build(&raw).unwrap();
    let remap = |i: usize| new.from_source(s.source_index(i));
    for skin in &mut rig.skins {
        for j in &mut skin.joints {
            *j = remap(*j);
        }
        skin.root = skin.root.map(remap);
    }
    for inst in &mut rig.instances {
        inst.node = remap(inst.node);
    }
    rig.skeleton = new;
}

fn source_of(rig: &Rig, name: &str) -> usize {
    let s = &rig.skeleton;
    (0..s.len())
        .find(|&i| s.name(i) == name)
        .map(|i| s.source_index(i))
        .unwrap_or_else(|| panic!("no joint {name}"))
}

fn diff(a: &Rig, b: &Rig, poses: usize) -> RigDiff {
    let o = RigDiffOptions::default();
    let p = random_pose_pairs(a, b, &o, poses, 7).unwrap();
    diff_rigs(a, b, &o, &p).unwrap()
}

#[test]
fn a_rig_equals_itself_and_its_gltf_conversion() {
    let a = humanoid();
    let d = diff(&a, &a.clone(), 5);
    assert!(d.equal, "{}", d.to_text());
    assert_eq!(
        d.weights.vertices,
        a.meshes
            .iter()
            .map(|m| m
                .primitives
                .iter()
                .map(|p| p.positions.len())
                .sum::<usize>())
            .sum::<usize>()
    );
    // The same rig written as .gltf with data URIs: different bytes, same rig.
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/humanoid_basic.glb");
    let file = crate::gltf_io::load(&path).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("copy.gltf");
    crate::gltf_io::write_posed(
        &file,
        &Pose::rest(&file.rig.skeleton),
        &out,
        crate::gltf_io::WriteOptions::default(),
    )
    .unwrap();
    let b = crate::gltf_io::load(&out).unwrap().rig;
    let d = diff(&a, &b, 5);
    assert!(d.equal, "{}", d.to_text());
    assert!(d.moved.is_empty(), "{}", d.to_text());
}

#[test]
fn a_weight_change_on_one_vertex_group_is_named() {
    let a = humanoid();
    let mut b = a.clone();
    let joint = a.skins[0]
        .joints
        .iter()
        .position(|&n| a.skeleton.name(n) == "forearm.L")
        .unwrap() as u16;
    let parent = a.skins[0]
        .joints
        .iter()
        .position(|&n| a.skeleton.name(n) == "upper_arm.L")
        .unwrap() as u16;
    // Hand half of forearm.L's weight to upper_arm.L on every vertex it influences.
    let mut planted = 0;
    for prim in b.meshes.iter_mut().flat_map(|m| &mut m.primitives) {
        let Some(infl) = &mut prim.influences else {
            continue;
        };
        let set = &mut infl.sets[0];
        for (js, ws) in set.joints.iter_mut().zip(&mut set.weights) {
            if let Some(k) = (0..4).find(|&k| js[k] == joint && ws[k] > 0.1) {
                if let Some(m) = (0..4).find(|&m| ws[m] == 0.0) {
                    ws[m] = ws[k] * 0.5;
                    js[m] = parent;
                    ws[k] *= 0.5;
                    planted += 1;
                }
            }
        }
    }
    assert!(planted > 10, "planted {planted}");
    let d = diff(&a, &b, 4);
    assert!(!d.equal);
    assert_eq!(d.weights.changed, planted);
    let names: Vec<&str> = d.weights.joints.iter().map(|j| j.joint.as_str()).collect();
    assert_eq!(names, ["forearm.L", "upper_arm.L"], "{}", d.to_text());
    assert!(d.reparented.is_empty() && d.bind.is_empty() && d.rest.is_empty());
    let poses = d.poses.as_ref().unwrap();
    assert!(poses.largest > 1e-3 * d.size, "{}", d.to_text());
    let worst = &poses.regions[0].joint;
    assert!(worst == "forearm.L" || worst == "hand.L", "{}", d.to_text());
}

#[test]
fn a_reparented_joint_is_named_with_both_parents() {
    let a = humanoid();
    let mut b = a.clone();
    let (hand, forearm, upper) = (
        source_of(&a, "hand.L"),
        source_of(&a, "forearm.L"),
        source_of(&a, "upper_arm.L"),
    );
    rebuild(&mut b, |raw| {
        raw[forearm].children.retain(|&c| c != hand);
        raw[upper].children.push(hand);
    });
    let d = diff(&a, &b, 0);
    assert_eq!(d.reparented.len(), 1, "{}", d.to_text());
    let r = &d.reparented[0];
    assert_eq!(
        (r.joint.as_str(), r.from.as_deref(), r.to.as_deref()),
        ("hand.L", Some("forearm.L"), Some("upper_arm.L"))
    );
    assert!(d.renamed.is_empty() && d.added.is_empty());
}

#[test]
fn a_changed_ibm_is_named_with_its_bind_errors() {
    let a = humanoid();
    let mut b = a.clone();
    let k = b.skins[0]
        .joints
        .iter()
        .position(|&n| b.skeleton.name(n) == "shin.R")
        .unwrap();
    b.skins[0].inverse_bind[k] =
        Affine3A::from_translation(Vec3::new(0.0, 0.01, 0.0)) * b.skins[0].inverse_bind[k];
    let d = diff(&a, &b, 3);
    assert_eq!(d.bind.len(), 1, "{}", d.to_text());
    let c = &d.bind[0];
    assert_eq!(c.joint, "shin.R");
    assert!((c.translation - 0.01).abs() < 1e-5, "{c:?}");
    assert!(c.bind_error_b > c.bind_error_a);
    assert!(d.poses.unwrap().largest > 0.009);
}

#[test]
fn a_renamed_joint_is_matched_by_place_and_reported() {
    let a = humanoid();
    let mut b = a.clone();
    let heel = source_of(&a, "heel.02.L");
    rebuild(&mut b, |raw| raw[heel].name = "heel_left".into());
    let d = diff(&a, &b, 2);
    assert_eq!(d.renamed.len(), 1, "{}", d.to_text());
    assert_eq!(
        (d.renamed[0].from.as_str(), d.renamed[0].to.as_str()),
        ("heel.02.L", "heel_left")
    );
    assert_eq!(d.renamed[0].matched_by, MatchedBy::Position);
    assert!(
        d.added.is_empty() && d.removed.is_empty(),
        "{}",
        d.to_text()
    );
    assert!(!d.equal);
    // Renaming a humanoid bone is matched through the map.
    let mut c = a.clone();
    let forearm = source_of(&a, "forearm.L");
    rebuild(&mut c, |raw| raw[forearm].name = "LeftForeArm".into());
    let d = diff(&a, &c, 0);
    assert_eq!(d.renamed.len(), 1, "{}", d.to_text());
    assert_eq!(d.renamed[0].matched_by, MatchedBy::Humanoid);
}

#[test]
fn a_moved_joint_is_a_rest_change() {
    let a = humanoid();
    let mut b = a.clone();
    let shin = source_of(&a, "shin.L");
    rebuild(&mut b, |raw| {
        raw[shin].rest.translation += Vec3::new(0.002, 0.0, 0.0)
    });
    let d = diff(&a, &b, 0);
    assert_eq!(d.rest.len(), 1, "{}", d.to_text());
    assert_eq!(d.rest[0].joint, "shin.L");
    assert!((d.rest[0].translation - 0.002).abs() < 1e-5);
    assert!(
        d.to_text().contains("shin.L: moved 0.002"),
        "{}",
        d.to_text()
    );
    // In the rest pose the shin and everything below it stand 2 mm aside, turned not at all;
    // the thigh above stays.
    let moved: Vec<&str> = d.moved.iter().map(|m| m.joint.as_str()).collect();
    assert!(
        moved.contains(&"shin.L") && moved.contains(&"foot.L"),
        "{moved:?}"
    );
    assert!(!moved.contains(&"thigh.L"), "{moved:?}");
    for m in &d.moved {
        assert!((m.distance - 0.002).abs() < 1e-5, "{m:?}");
        assert!(m.rotation_deg < 1e-3, "{m:?}");
    }
    assert!(
        d.to_text().contains("joints moved in the rest pose"),
        "{}",
        d.to_text()
    );
}

#[test]
fn added_and_removed_joints_and_missing_skins() {
    let a = load("tests/fixtures/models/huesitos.glb");
    let b = load("tests/fixtures/models/simple_skin.gltf");
    let d = diff_rigs(&a, &b, &RigDiffOptions::default(), &[]).unwrap();
    assert!(!d.equal);
    let matched = d.joints[0] - d.removed.len();
    assert_eq!(d.joints[1] - d.added.len(), matched, "{}", d.to_text());
    assert_eq!((d.joints[0], d.joints[1]), (9, 2));
    assert!(d.removed.len() >= 7, "{}", d.to_text());
    let o = RigDiffOptions {
        skin_b: 3,
        ..RigDiffOptions::default()
    };
    assert_eq!(
        diff_rigs(&a, &b, &o, &[]).unwrap_err(),
        RigDiffError::NoSkin {
            rig: "B",
            skin: 3,
            count: 1
        }
    );
}

#[test]
fn a_pose_of_a_is_carried_to_the_same_joints_of_a_renamed_b() {
    let a = humanoid();
    let mut b = a.clone();
    let forearm = source_of(&a, "forearm.L");
    rebuild(&mut b, |raw| raw[forearm].name = "lowerarm_l".into());
    let s = &a.skeleton;
    let find = |name: &str| (0..s.len()).find(|&i| s.name(i) == name).unwrap();
    let mut pose = Pose::rest(s);
    let (fa, root) = (find("forearm.L"), 0);
    pose.locals[fa].rotation *= glam::Quat::from_rotation_z(0.7);
    pose.locals[root].translation += Vec3::new(0.0, 0.2, 0.0);
    let o = RigDiffOptions::default();
    let pairs = carried_pose_pairs(&a, &b, &o, vec![("bent".into(), pose.clone())]).unwrap();
    let fb = (0..b.skeleton.len())
        .find(|&i| b.skeleton.name(i) == "lowerarm_l")
        .unwrap();
    let pb = &pairs[0].b;
    assert!(
        pb.locals[fb]
            .rotation
            .angle_between(pose.locals[fa].rotation)
            < 1e-5
    );
    let rb = b.skeleton.from_source(s.source_index(root));
    assert!((pb.locals[rb].translation - pose.locals[root].translation).length() < 1e-6);
    // Posed alike, the renamed rig's surface does not move apart.
    let d = diff_rigs(&a, &b, &o, &pairs).unwrap();
    assert!(d.poses.as_ref().unwrap().largest < 1e-5, "{}", d.to_text());
    assert_eq!(d.renamed.len(), 1);
}
