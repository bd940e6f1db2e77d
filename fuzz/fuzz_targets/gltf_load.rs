//! Bytes → glTF load, then FK, bounds, inspect, animation sampling, the writer (an empty pose
//! must give the input back) and a small render of whatever loads.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("/nonexistent-fuzz-dir/case.glb");
    let Ok(file) = rigpose::load_bytes(path, data.to_vec()) else {
        return;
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
    let options = rigpose::RenderOptions {
        width: 16,
        height: 16,
        ssaa: 1,
        ..Default::default()
    };
    let _ = rigpose::render(rig, &moved, &options);
});
