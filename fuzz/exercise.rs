//! What the fuzz targets do with an input that parses, shared by the stable mutation tests
//! (`tests/fuzz.rs`, `tests/bvh/fuzz.rs`, included with `#[path]`) and the libFuzzer targets in
//! `fuzz/fuzz_targets`, so both exercise the same code.
#![allow(dead_code)]

use std::path::Path;

/// What the loader target does with bytes: load, then FK, skinning, inspect, sampling, the
/// writer and a small render of what loads.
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
    for anim in &rig.animations {
        let mut p = pose.clone();
        let _ = anim.sample_into(anim.duration() * 0.5, &mut p);
    }
    // The writer: an unchanged pose must give the input back byte for byte; a moved node,
    // the other container and a bake must not panic.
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
    for kind in [ContainerKind::Glb, ContainerKind::Json] {
        let _ = posed_bytes(&file, &moved, kind, false);
    }
    let _ = posed_bytes(&file, &moved, file.container.kind, true);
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
