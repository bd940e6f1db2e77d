//! Bytes → pose file parse, then applied (IK included) to the sample humanoid.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

#[path = "../exercise.rs"]
mod exercise;

fn file() -> &'static rigpose::GltfFile {
    static FILE: OnceLock<rigpose::GltfFile> = OnceLock::new();
    FILE.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../samples/humanoid.glb");
        rigpose::load(path.as_ref()).expect("the sample loads")
    })
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(spec) = rigpose::parse_pose("case.json", &text) else {
        return;
    };
    let Ok((pose, _)) = rigpose::PoseEdits::from(spec).apply_with_ik(&file().rig) else {
        return;
    };
    // What the pose writes must be valid (parsed strictly, rotations unit), baked or not.
    exercise::write_and_check(file(), &pose, data.len() % 8 == 0);
});
