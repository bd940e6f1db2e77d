//! Bytes → pose file parse, then applied (IK included) to the sample humanoid.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

fn rig() -> &'static rigpose::Rig {
    static RIG: OnceLock<rigpose::Rig> = OnceLock::new();
    RIG.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../samples/humanoid.glb");
        rigpose::load(path.as_ref()).expect("the sample loads").rig
    })
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(spec) = rigpose::parse_pose("case.json", &text) else {
        return;
    };
    let _ = rigpose::PoseEdits::from(spec).apply_with_ik(rig());
});
