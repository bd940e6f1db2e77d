//! Bytes → BVH parse, then FK of the first and last frames, the model skeleton and pose, and
//! (when the bones map) a retarget of up to 20 frames onto the sample humanoid with feet held.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

#[path = "../exercise.rs"]
mod exercise;

fn rig() -> &'static rigpose::Rig {
    static RIG: OnceLock<rigpose::Rig> = OnceLock::new();
    RIG.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../samples/humanoid.glb");
        rigpose::load(path.as_ref()).expect("the sample loads").rig
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(rigpose::bvh::BvhFile { bvh, warnings }) =
        rigpose::bvh::parse_bytes(data, Path::new("case.bvh"))
    else {
        return;
    };
    for w in &warnings {
        assert!(!w.to_string().contains('\n'));
    }
    let last = bvh.frame_count().saturating_sub(1);
    let _ = bvh.summary(last);
    let _ = bvh.world(0);
    let skeleton = bvh.to_skeleton();
    let _ = bvh.pose(&skeleton, last);
    assert!(exercise::retarget_onto(&bvh, &skeleton, rig()).is_ok());
});
