//! Bytes → BVH parse, then FK of the first and last frames, the model skeleton and pose, the
//! humanoid map, and a retarget of up to 20 frames onto the sample humanoid.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use rigpose::humanoid::{HumanoidMap, JointTree};

fn rig() -> &'static rigpose::Rig {
    static RIG: OnceLock<rigpose::Rig> = OnceLock::new();
    RIG.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../samples/humanoid.glb");
        rigpose::load(path.as_ref())
            .expect("the sample loads")
            .rig
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(bvh) = rigpose::bvh::parse_bytes(data, Path::new("case.bvh")) else {
        return;
    };
    let last = bvh.frame_count().saturating_sub(1);
    let _ = bvh.summary(last);
    let _ = bvh.world(0);
    let skeleton = bvh.to_skeleton();
    let _ = bvh.pose(&skeleton, last);
    let map = HumanoidMap::detect(&JointTree::from_nodes(&skeleton.skeleton, &skeleton.joint_nodes));
    let sample = rig();
    let target_map = HumanoidMap::detect(&JointTree::from_skin(sample, 0));
    let Ok(r) = rigpose::Retargeter::new(
        rigpose::Character { skeleton: &skeleton.skeleton, map: &map },
        rigpose::Character { skeleton: &sample.skeleton, map: &target_map },
    ) else {
        return;
    };
    let motion = rigpose::Motion {
        skeleton: &skeleton.skeleton,
        map: &map,
        frames: rigpose::MotionFrames::Bvh(&bvh, &skeleton),
    };
    let times: Vec<f32> = motion.native_times().into_iter().take(20).collect();
    let _ = rigpose::retarget_times(&r, &motion, &sample.skeleton, &times);
});
