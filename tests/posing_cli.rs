//! The posing options of `rigpose pose` on the written files: `--mirror`, the IK options
//! (`--lock`, `--stiffness`, `--pin`, `--chain-length`, `--limits humanoid`, `--look-at`,
//! `--full-body`) and the one-line errors of solvers that do not handle a problem.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::Vec3;
use rigpose::humanoid::{mirror_name, HumanBone as B};
use rigpose::{forward_kinematics, load, world_rotation, Pose, Rig, WorldTransforms};

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb")
}

fn fixture_humanoid() -> PathBuf {
    common::fixture_models().join("humanoid_basic.glb")
}

/// Runs rigpose; panics unless it exits 0. Returns stdout.
fn rigpose_ok(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_rigpose"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Runs rigpose expecting exit 2 and one error line; returns that line.
fn rigpose_error(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_rigpose"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| !l.starts_with("rigpose: warning"))
        .collect();
    assert_eq!(lines.len(), 1, "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"));
    lines[0].to_string()
}

/// Poses `model` with `args` into a temporary file and loads the written file.
fn posed(model: &Path, args: &[&str]) -> Rig {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    let mut all = vec![
        "pose",
        model.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ];
    all.extend_from_slice(args);
    rigpose_ok(&all);
    load(&out).unwrap().rig
}

/// World transforms of a written file's rest pose (the pose it holds).
fn world(rig: &Rig) -> WorldTransforms {
    let mut w = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, &Pose::rest(&rig.skeleton), &mut w);
    w
}

fn position(w: &WorldTransforms, j: usize) -> Vec3 {
    Vec3::from(w.matrices[j].translation)
}

fn joint(rig: &Rig, bone: B) -> usize {
    rigpose::detect_humanoid(rig, 0).get(bone).unwrap()
}

fn height(rig: &Rig) -> f32 {
    rigpose::character_size(rigpose::posed_bounds(rig, &world(rig)))
}

fn target(v: Vec3) -> String {
    format!("{},{},{}", v.x, v.y, v.z)
}

#[test]
fn mirror_makes_wave_wave_the_other_hand() {
    let wave = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/poses/wave.json");
    let wave = wave.to_str().unwrap();
    let original = posed(&sample(), &["--pose", wave]);
    let mirrored = posed(&sample(), &["--pose", wave, "--mirror"]);
    let rest = load(&sample()).unwrap().rig;
    let (wr, wo, wm) = (world(&rest), world(&original), world(&mirrored));
    let s = &rest.skeleton;
    let (l, r) = (joint(&rest, B::LeftHand), joint(&rest, B::RightHand));
    let normal = (position(&wr, l) - position(&wr, r)).normalize();
    let centre = (position(&wr, l) + position(&wr, r)) / 2.0;
    let reflect = |p: Vec3| p - 2.0 * (p - centre).dot(normal) * normal;
    let h = height(&rest);
    for &j in &rest.skins[0].joints {
        let partner = mirror_name(s.name(j))
            .and_then(|n| {
                rest.skins[0]
                    .joints
                    .iter()
                    .copied()
                    .find(|&k| s.name(k) == n)
            })
            .unwrap_or(j);
        let off = (position(&wm, j) - reflect(position(&wo, partner))).length() / h;
        assert!(off <= 1e-4, "{}: {off} of the height off", s.name(j));
    }
    // The left hand now does what the right one did: it is raised less than the right one.
    assert!((position(&wo, l) - position(&wm, r)).length() > 0.05 * h);
}

#[test]
fn lock_chain_length_pin_and_stiffness_shape_what_moves() {
    let model = fixture_humanoid();
    let rest = load(&model).unwrap().rig;
    let wr = world(&rest);
    let h = height(&rest);
    let [hand, lower, upper, other] =
        [B::LeftHand, B::LeftLowerArm, B::LeftUpperArm, B::RightHand].map(|b| joint(&rest, b));
    let goal = position(&wr, hand) + Vec3::new(0.05, 0.1, 0.15) * h;
    let t = format!("@leftHand={}", target(goal));
    let turned = |rig: &Rig, j: usize| {
        rig.skeleton.rest()[j]
            .rotation
            .angle_between(rest.skeleton.rest()[j].rotation)
            .to_degrees()
    };
    let reached = |rig: &Rig| (position(&world(rig), hand) - goal).length() <= 1e-3 * h;

    let free = posed(&model, &["--target", &t]);
    assert!(reached(&free));
    assert!(turned(&free, lower) > 1.0 && turned(&free, upper) > 1.0);

    let locked = posed(&model, &["--target", &t, "--lock", "@leftLowerArm"]);
    assert!(turned(&locked, lower) < 1e-3, "a locked joint turned");
    assert!(turned(&locked, upper) > 1.0);

    // A chain of one joint: the hand's parent, the forearm, moves; the upper arm stays.
    let short = posed(&model, &["--target", &t, "--chain-length", "1"]);
    assert!(
        turned(&short, upper) < 1e-3,
        "the upper arm turned with --chain-length 1"
    );
    assert!(turned(&short, lower) > 1.0);

    let stiff = posed(
        &model,
        &["--target", &t, "--stiffness", "@leftUpperArm=100"],
    );
    assert!(reached(&stiff));
    assert!(
        turned(&stiff, upper) < turned(&free, upper),
        "a stiffer upper arm turned as much: {} vs {}",
        turned(&stiff, upper),
        turned(&free, upper)
    );

    // Without the humanoid defaults the other hand drifts; --pin holds it again.
    let pinned = posed(
        &model,
        &["--target", &t, "--full-body", "--pin", "@rightHand"],
    );
    assert!(reached(&pinned));
    let drift = (position(&world(&pinned), other) - position(&wr, other)).length();
    assert!(drift <= 1e-3 * h, "the pinned hand moved {drift}");
}

#[test]
fn look_at_turns_the_head_to_face_the_point() {
    let model = sample();
    let rest = load(&model).unwrap().rig;
    let wr = world(&rest);
    let head = joint(&rest, B::Head);
    let h = height(&rest);
    let at = position(&wr, head) + Vec3::new(0.6, 0.2, 1.0) * h;
    let rig = posed(&model, &["--look-at", &format!("@head={}", target(at))]);
    let w = world(&rig);
    // --look-at aims the head's axis that faced the front (+Z) at rest.
    let axis = world_rotation(&wr.matrices[head]).inverse() * Vec3::Z;
    let aimed = world_rotation(&w.matrices[head]) * axis;
    let to = at - position(&w, head);
    let error = aimed.cross(to).length().atan2(aimed.dot(to)).to_degrees();
    assert!(error <= 0.1, "head {error}° off the point");
}

#[test]
fn humanoid_limits_need_a_humanoid_and_solvers_refuse_what_they_cannot_do() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    let out = out.to_str().unwrap();
    let creature = common::fixture_models().join("Testwuson.glb");
    let line = rigpose_error(&[
        "pose",
        creature.to_str().unwrap(),
        "-o",
        out,
        "--target",
        "Neck=0,0,0",
        "--limits",
        "humanoid",
    ]);
    assert!(
        line.contains("Testwuson.glb") && line.contains("\"humanoid\" needs a humanoid map"),
        "{line}"
    );
    let model = fixture_humanoid();
    let pose = dir.path().join("stretch.json");
    std::fs::write(
        &pose,
        r#"{ "ik": { "solver": "ccd", "targets": [ { "joint": "@leftHand", "position": [0.5, 1.2, 0.2], "stretch": { "max": 1.2 } } ] } }"#,
    )
    .unwrap();
    let line = rigpose_error(&[
        "pose",
        model.to_str().unwrap(),
        "-o",
        out,
        "--pose",
        pose.to_str().unwrap(),
    ]);
    assert!(
        line.contains("ik.solver: the ccd solver does not handle stretching bones"),
        "{line}"
    );
    let line = rigpose_error(&[
        "pose",
        model.to_str().unwrap(),
        "-o",
        out,
        "--look-at",
        "@head=0,1,2",
        "--solver",
        "two-bone",
    ]);
    assert!(
        line.contains("the two-bone solver does not handle goals without a position"),
        "{line}"
    );
    let simple = common::fixture_models().join("simple_skin.gltf");
    let line = rigpose_error(&["pose", simple.to_str().unwrap(), "-o", out, "--mirror"]);
    assert!(
        line.contains("simple_skin.gltf")
            && line.contains("mirror: the skin has no left/right pairs"),
        "{line}"
    );
    assert!(!Path::new(out).exists());
}

#[test]
fn bench_ik_runs_the_aim_humanoid_limits_and_natural_problem_sets() {
    let sample = sample();
    let out = rigpose_ok(&[
        "bench-ik",
        sample.to_str().unwrap(),
        "--count",
        "5",
        "--solvers",
        "dls,gauss-newton,two-bone",
        "--problems",
        "aim,humanoid-limits,natural",
    ]);
    let lines: Vec<&str> = out.lines().collect();
    let header = |start: &str| {
        lines
            .iter()
            .position(|l| l.starts_with(start))
            .unwrap_or_else(|| panic!("no {start:?} table in {out}"))
    };
    for (set, solved) in [
        ("aim:", true),
        ("humanoid limits:", false),
        ("natural:", true),
    ] {
        let at = header(set);
        assert!(lines[at].contains("5 problems"), "{}", lines[at]);
        // Two rows: two-bone only runs on the four limbs.
        assert!(lines[at + 3].starts_with("| dls | "), "{}", lines[at + 3]);
        assert!(
            lines[at + 4].starts_with("| gauss-newton | "),
            "{}",
            lines[at + 4]
        );
        assert!(lines.get(at + 5).is_none_or(|l| l.is_empty()), "{out}");
        if solved {
            // Reachable by construction; dls solves every one of them.
            assert!(
                lines[at + 3].starts_with("| dls | 100.0% |"),
                "{}",
                lines[at + 3]
            );
        }
    }
}

/// A deterministic stream of numbers in [-1, 1).
fn numbers(seed: u64) -> impl FnMut() -> f32 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 40) as f32 / (1u64 << 23) as f32) - 1.0
    }
}

#[test]
fn under_limits_humanoid_the_written_joint_angles_lie_in_range() {
    let model = fixture_humanoid();
    let rest = load(&model).unwrap().rig;
    let wr = world(&rest);
    let h = height(&rest);
    let mut next = numbers(5);
    for case in 0..3 {
        let mut offset = || Vec3::new(next(), next(), next()) * (0.4 * h);
        let hand = position(&wr, joint(&rest, B::RightHand)) + offset();
        let foot = position(&wr, joint(&rest, B::LeftFoot)) + offset();
        let (t1, t2) = (
            format!("@rightHand={}", target(hand)),
            format!("@leftFoot={}", target(foot)),
        );
        let written = posed(
            &model,
            &["--target", &t1, "--target", &t2, "--limits", "humanoid"],
        );
        // The limits the solver used, from the same edits through the library.
        let text = format!(
            r#"{{ "ik": {{ "limits": "humanoid", "targets": [
                {{ "joint": "@rightHand", "position": [{}, {}, {}] }},
                {{ "joint": "@leftFoot", "position": [{}, {}, {}] }} ] }} }}"#,
            hand.x, hand.y, hand.z, foot.x, foot.y, foot.z
        );
        let edits = rigpose::PoseEdits::from(rigpose::parse_pose("p.json", &text).unwrap());
        let (_, outcome) = edits.apply_with_ik(&rest).unwrap();
        let problem = outcome.unwrap().problem;
        let mut checked = 0;
        for (j, limit) in problem.limits() {
            let offset =
                rest.skeleton.rest()[j].rotation.inverse() * written.skeleton.rest()[j].rotation;
            // The angle from the offset to the nearest allowed one, in f64 (2·atan2(|v|, |w|)
            // of their difference).
            let (a, b) = (
                limit.project(offset).as_dquat().normalize(),
                offset.as_dquat().normalize(),
            );
            let d = a * b.inverse();
            let angle = 2.0 * glam::DVec3::new(d.x, d.y, d.z).length().atan2(d.w.abs());
            assert!(
                angle <= 2e-3,
                "case {case}: {} is {angle} rad outside {limit:?} in the written file",
                rest.skeleton.name(j)
            );
            checked += 1;
        }
        assert!(checked >= 15, "only {checked} limits");
    }
}

#[test]
fn stretch_is_written_as_the_childrens_translations() {
    let model = fixture_humanoid();
    let rest = load(&model).unwrap().rig;
    let wr = world(&rest);
    let [upper, lower, hand] =
        [B::LeftUpperArm, B::LeftLowerArm, B::LeftHand].map(|b| joint(&rest, b));
    let (pu, pl, ph) = (
        position(&wr, upper),
        position(&wr, lower),
        position(&wr, hand),
    );
    let reach = (pl - pu).length() + (ph - pl).length();
    let goal = pu + Vec3::new(1.0, -0.2, 0.3).normalize() * (1.1 * reach);
    let dir = tempfile::tempdir().unwrap();
    let pose = dir.path().join("stretch.json");
    std::fs::write(
        &pose,
        format!(
            r#"{{ "ik": {{ "targets": [ {{ "joint": "@leftHand", "position": [{}, {}, {}],
                "chain_length": 2, "stretch": {{ "max": 1.2 }} }} ] }} }}"#,
            goal.x, goal.y, goal.z
        ),
    )
    .unwrap();
    let report = dir.path().join("report.json");
    let written = posed(
        &model,
        &[
            "--pose",
            pose.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
        ],
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(report["converged"], true, "{report}");
    let ratios = report["stretch"].as_array().unwrap();
    assert!(!ratios.is_empty());
    for r in ratios {
        let name = r["joint"].as_str().unwrap();
        let ratio = r["ratio"].as_f64().unwrap() as f32;
        assert!((1.0..=1.2 + 1e-5).contains(&ratio), "{name}: {ratio}");
        // Each child's translation in the written file is its rest translation × the ratio.
        let j = (0..rest.skeleton.len())
            .find(|&j| rest.skeleton.name(j) == name)
            .unwrap();
        for c in (0..rest.skeleton.len()).filter(|&c| rest.skeleton.parent(c) == Some(j)) {
            let (before, after) = (
                rest.skeleton.rest()[c].translation,
                written.skeleton.rest()[c].translation,
            );
            assert!(
                (after - before * ratio).length() <= 1e-5 * before.length().max(1.0),
                "{}: {after} is not {before} × {ratio}",
                rest.skeleton.name(c)
            );
        }
    }
    let reached = (position(&world(&written), hand) - goal).length();
    assert!(reached <= 1e-3 * height(&rest), "{reached}");
}
