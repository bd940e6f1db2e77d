//! The bundled sample rig and pose files.

use std::path::Path;

use rigpose::load;
use rigpose::parse_pose;
use rigpose::PoseEdits;
use rigpose::{forward_kinematics, WorldTransforms};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_sample_pose_applies_and_the_wave_raises_the_left_hand() {
    let file = load(&root().join("samples/humanoid.glb")).unwrap();
    let rig = &file.rig;
    let hand = (0..rig.skeleton.len())
        .find(|&i| rig.skeleton.name(i) == "hand.L")
        .unwrap();
    let mut rest = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(
        &rig.skeleton,
        &rigpose::Pose::rest(&rig.skeleton),
        &mut rest,
    );
    let mut seen = 0;
    for entry in std::fs::read_dir(root().join("samples/poses")).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.display().to_string();
        let pose = PoseEdits::from(parse_pose(&name, &text).unwrap())
            .apply(rig)
            .unwrap();
        let mut world = WorldTransforms::new(&rig.skeleton);
        forward_kinematics(&rig.skeleton, &pose, &mut world);
        if path.file_name().unwrap() == "wave.json" {
            let lift = world.matrices[hand].translation.y - rest.matrices[hand].translation.y;
            assert!(lift > 0.3, "the wave lifts hand.L by only {lift}");
        }
        seen += 1;
    }
    assert!(seen >= 4);
}
