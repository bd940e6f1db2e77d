//! Bytes → glTF load, then FK, bounds, inspect and animation sampling of whatever loads.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("/nonexistent-fuzz-dir/case.glb");
    let Ok(file) = rigpose::gltf_io::load_bytes(path, data.to_vec()) else {
        return;
    };
    let rig = &file.rig;
    let pose = rigpose::Pose::rest(&rig.skeleton);
    let mut world = rigpose::WorldTransforms::new(&rig.skeleton);
    rigpose::forward_kinematics(&rig.skeleton, &pose, &mut world);
    let _ = rigpose::model::geometry::posed_bounds(rig, &world);
    let report = rigpose::inspect::inspect(rig, &pose);
    for skin in &report.skins {
        let _ = skin.joints_in_tree_order();
    }
    for anim in &rig.animations {
        let mut p = pose.clone();
        let _ = anim.sample_into(anim.duration() * 0.5, &mut p);
    }
});
