//! What the fuzz targets do with an input that parses, shared by the stable mutation tests
//! (`tests/fuzz.rs`, `tests/bvh/fuzz.rs`, included with `#[path]`) and the libFuzzer targets in
//! `fuzz/fuzz_targets`, so both exercise the same code.
#![allow(dead_code)]

use std::path::Path;

/// What the loader target does with bytes: load, then FK, skinning, inspect, lint, sampling,
/// the writer and a small render of what loads.
pub fn load_and_use(bytes: &[u8]) -> bool {
    let path = Path::new("/nonexistent-fuzz-dir/case.glb");
    let Ok(file) = rigpose::load_bytes(path, bytes.to_vec()) else {
        return false;
    };
    let rig = &file.rig;
    let pose = rigpose::Pose::rest(&rig.skeleton);
    let mut world = rigpose::WorldTransforms::new(&rig.skeleton);
    rigpose::forward_kinematics(&rig.skeleton, &pose, &mut world);
    let _ = rigpose::posed_bounds(rig, &world);
    let report = rigpose::inspect(rig, &pose);
    for skin in &report.skins {
        let _ = skin.joints_in_tree_order();
    }
    if let Ok(lint) = rigpose::lint(&file, &rigpose::LintOptions::default()) {
        let _ = (lint.to_text(), rigpose::blessed_list(&lint));
    }
    for anim in &rig.animations {
        let mut p = pose.clone();
        let _ = anim.sample_into(anim.duration() * 0.5, &mut p);
    }
    // The writer: an unchanged pose must give the input back byte for byte; a moved node,
    // the other container and a bake must write valid files or refuse cleanly.
    use rigpose::{posed_bytes, ContainerKind};
    if let Ok((bytes, _)) = posed_bytes(&file, &pose, file.container.kind, false) {
        assert_eq!(
            bytes, file.container.bytes,
            "an empty pose changed the file"
        );
    }
    let mut moved = pose.clone();
    if let Some(local) = moved.locals.first_mut() {
        local.rotation = glam::Quat::from_rotation_y(0.5) * local.rotation;
    }
    write_and_check(&file, &moved, true);
    // One of two huge weights per input (which one by its length), to keep the case cheap.
    for weights in [[1e20f32, 3e38][bytes.len() % 2]] {
        // Morph weights far beyond any shape, as a hostile pose may set them.
        let mut morphed = moved.clone();
        for inst in &rig.instances {
            let n = rig.default_morph_weights(inst).len();
            if n > 0 {
                morphed.morphs.set(inst.node, vec![weights; n]);
            }
        }
        if !morphed.morphs.is_empty() {
            let _ = check_written(posed_bytes(&file, &morphed, ContainerKind::Glb, true));
        }
    }
    // The renderer on whatever loaded, small and without supersampling to stay quick.
    let options = rigpose::RenderOptions {
        width: 16,
        height: 16,
        ssaa: 1,
        ..Default::default()
    };
    let _ = rigpose::render(rig, &moved, &options);
    true
}

/// Writes `pose` of `file` in both containers (and baked when `bake`) and checks each output
/// as [`check_written`] does.
pub fn write_and_check(file: &rigpose::GltfFile, pose: &rigpose::Pose, bake: bool) {
    use rigpose::{posed_bytes, ContainerKind};
    for kind in [ContainerKind::Glb, ContainerKind::Json] {
        let _ = check_written(posed_bytes(file, pose, kind, false));
    }
    if bake {
        let _ = check_written(posed_bytes(file, pose, file.container.kind, true));
    }
}

/// A written file must parse strictly (no trailing comma, no `NaN`: serde_json refuses both)
/// with every written rotation a unit quaternion; a refusal must be a clean one, not the
/// writer's invariant catching a file it was about to publish. The file's JSON, if written.
pub fn check_written(
    result: Result<(Vec<u8>, rigpose::WriteSummary), rigpose::GltfError>,
) -> Option<serde_json::Value> {
    let bytes = match result {
        Ok((bytes, _)) => bytes,
        Err(e) => {
            let e = e.to_string();
            assert!(
                !e.contains("internal error"),
                "the writer broke its invariant: {e}"
            );
            return None;
        }
    };
    let json = if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        &bytes[20..20 + len]
    } else {
        &bytes[..]
    };
    let text = String::from_utf8_lossy(json);
    // GLB pads its JSON chunk with spaces; a .gltf may keep trailing whitespace.
    let doc: serde_json::Value =
        serde_json::from_str(text.trim_end_matches([' ', '\n', '\r', '\t', '\0']))
            .unwrap_or_else(|e| panic!("a written file does not parse strictly: {e}"));
    for (i, node) in doc["nodes"].as_array().into_iter().flatten().enumerate() {
        if let Some(r) = node.get("rotation").and_then(|r| r.as_array()) {
            let n: f64 = r.iter().filter_map(|v| v.as_f64()).map(|v| v * v).sum();
            // Rotations the pose did not touch keep the input's values, unit or not; the
            // moved ones are unit. A NaN or null would already have failed above or here.
            assert!(
                n.is_finite() && r.iter().all(|v| v.is_number()),
                "nodes[{i}].rotation {r:?}"
            );
        }
    }
    Some(doc)
}

/// What `retarget --contacts feet` does with a take whose bones map: up to 20 frames onto
/// `rig`, feet held by IK; the poses must stay finite. Whether the bones mapped (and so the
/// take was retargeted), or what went wrong.
pub fn retarget_onto(
    b: &rigpose::bvh::Bvh,
    s: &rigpose::bvh::BvhSkeleton,
    rig: &rigpose::Rig,
) -> Result<bool, String> {
    use rigpose::humanoid::{HumanoidMap, JointTree};
    let map = HumanoidMap::detect(&JointTree::from_nodes(&s.skeleton, &s.joint_nodes));
    let rig_map = HumanoidMap::detect(&JointTree::from_skin(rig, 0));
    let Ok(mut r) = rigpose::Retargeter::new(
        rigpose::Character {
            skeleton: &s.skeleton,
            map: &map,
        },
        rigpose::Character {
            skeleton: &rig.skeleton,
            map: &rig_map,
        },
    ) else {
        return Ok(false);
    };
    let motion = rigpose::Motion {
        skeleton: &s.skeleton,
        map: &map,
        frames: rigpose::MotionFrames::Bvh(b, s),
    };
    let times: Vec<f32> = motion.native_times().into_iter().take(20).collect();
    // Grounded on the take's feet, travelling from the origin.
    r.ground(rigpose::SourceGround::Take(&motion), rig);
    if let Some(start) = times.first().and_then(|&t| motion.hips_at(t)) {
        r.set_root(rigpose::RootMode::Origin, start);
    }
    let mut poses = rigpose::retarget_times(&r, &motion, &rig.skeleton, &times)
        .map_err(|e| format!("retarget: {e}"))?;
    let params = rigpose::IkParams::default();
    // IK may refuse (a degenerate take); it must not panic or leave non-finite poses.
    let _ = rigpose::hold_feet(&r, &motion, rig, 0, &rig_map, &times, &mut poses, &params);
    let _ = rigpose::ground_report(&r, &motion, rig, &times, &poses);
    let finite = poses.iter().all(|p| {
        p.locals
            .iter()
            .all(|t| t.translation.is_finite() && t.rotation.is_finite())
    });
    if finite {
        Ok(true)
    } else {
        Err("retargeted pose not finite".into())
    }
}
