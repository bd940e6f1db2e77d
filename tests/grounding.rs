//! Retargeted motion stands on the target's floor: the written clips are read back with the
//! library, their meshes skinned at sampled frames, and the lowest vertex compared with the rest
//! mesh's, while the source's feet are on the source's floor. The CMU take drives every fixture
//! rig that has a humanoid map; a hand-made take (Z-up, centimetres, a root OFFSET, the floor on a
//! 12 cm stage, shorter legs) checks that the rule is not fitted to one take, and `--root`.

mod common;

use std::path::{Path, PathBuf};

use glam::{DVec3, Quat, Vec3, Vec3Swizzles};
use rigpose::bvh::Bvh;
use rigpose::{instance_geometry, GeometryScratch, Pose, Rig};
use serde_json::Value;

use common::{fixture_model_files, node, run_rigpose as rigpose, world, Run};

#[track_caller]
fn ok(args: &[&str]) -> Run {
    let r = rigpose(args);
    assert_eq!(r.code, 0, "{args:?} failed: {}", r.stderr);
    r
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The lowest point (along +Y) of every mesh of `rig` in `pose`.
fn lowest_vertex(rig: &Rig, pose: &Pose) -> f32 {
    let w = world(rig, pose);
    let (mut scratch, mut prims) = (GeometryScratch::default(), Vec::new());
    let mut low = f32::INFINITY;
    for inst in &rig.instances {
        instance_geometry(rig, &w, inst, &mut scratch, &mut prims);
        for p in &prims {
            low = p.positions.iter().fold(low, |l, v| l.min(v.y));
        }
    }
    assert!(low.is_finite(), "no geometry");
    low
}

/// The rest mesh's floor (lowest point) and height (extent along +Y).
fn floor_and_height(rig: &Rig) -> (f32, f32) {
    let rest = Pose::rest(&rig.skeleton);
    let floor = lowest_vertex(rig, &rest);
    let w = world(rig, &rest);
    let (mut scratch, mut prims) = (GeometryScratch::default(), Vec::new());
    let mut top = f32::NEG_INFINITY;
    for inst in &rig.instances {
        instance_geometry(rig, &w, inst, &mut scratch, &mut prims);
        for p in &prims {
            top = p.positions.iter().fold(top, |t, v| t.max(v.y));
        }
    }
    (floor, top - floor)
}

/// Clip `clip` of `rig` at `t` seconds.
fn clip_pose(rig: &Rig, clip: &str, t: f32) -> Pose {
    let a = rig
        .find_animation(clip)
        .unwrap_or_else(|| panic!("no clip {clip}"));
    let mut pose = Pose::rest(&rig.skeleton);
    rig.animations[a].sample_into(t, &mut pose).unwrap();
    pose
}

/// Per frame, the take's lowest foot or toe joint along `up` (End Sites left out).
fn take_feet(bvh: &Bvh, up: DVec3) -> Vec<f64> {
    let feet: Vec<usize> = (0..bvh.joints().len())
        .filter(|&j| {
            let n = bvh.joints()[j].name();
            n.contains("Foot") || n.contains("Toe")
        })
        .collect();
    assert_eq!(feet.len(), 4, "feet and toes of both sides");
    (0..bvh.frame_count())
        .map(|f| {
            let p = bvh.world_positions(f).unwrap();
            feet.iter()
                .map(|&j| p[j].dot(up))
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// The extent of a frame's joints along `up`.
fn take_height(bvh: &Bvh, frame: usize, up: DVec3) -> f64 {
    let h: Vec<f64> = bvh
        .world_positions(frame)
        .unwrap()
        .iter()
        .map(|p| p.dot(up))
        .collect();
    h.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - h.iter().copied().fold(f64::INFINITY, f64::min)
}

#[test]
fn a_cmu_take_stands_on_the_floor_of_every_humanoid() {
    let dir = tempfile::tempdir().unwrap();
    let take = repo("tests/fixtures/bvh/01_01.bvh");
    let bvh = rigpose::bvh::read(&take).unwrap().bvh;
    let feet = take_feet(&bvh, DVec3::Y);
    // 01_01 starts standing still for a second: the median of its lowest foot joint then is
    // the floor (frame 0 alone has a toe 0.4 units below it); "on the floor" is within 1.5% of
    // the actor's height of it (0.37 units, about 2 cm).
    let mut standing = feet[..120].to_vec();
    standing.sort_by(f64::total_cmp);
    let (floor_s, near) = (standing[60], 0.015 * take_height(&bvh, 0, DVec3::Y));
    let mut models = vec![repo("samples/humanoid.glb")];
    models.extend(fixture_model_files());
    let mut grounded = Vec::new();
    for model in &models {
        let out = dir.path().join("out.glb");
        let r = rigpose(&[
            "retarget",
            &s(model),
            "--from",
            &s(&take),
            "--range",
            "0..600",
            "-o",
            &s(&out),
            "-q",
            "--force",
        ]);
        if r.code != 0 {
            // Only rigs without a humanoid map (a quadruped, bone trees, a two-joint skin).
            assert!(
                r.stderr.contains("humanoid map lacks"),
                "{model:?}: {}",
                r.stderr
            );
            continue;
        }
        let rig = rigpose::load(&out).unwrap().rig;
        let (floor, height) = floor_and_height(&rig);
        let (mut worst, mut checked) = (0.0f32, 0);
        for f in (0..=600).step_by(10) {
            if feet[f] - floor_s > near {
                continue;
            }
            let pose = clip_pose(&rig, "01_01", f as f32 * 0.0083333);
            let d = lowest_vertex(&rig, &pose) - floor;
            if d.abs() > worst.abs() {
                worst = d;
            }
            checked += 1;
        }
        let name = model.file_name().unwrap().to_string_lossy().into_owned();
        eprintln!(
            "{name}: lowest vertex off the floor by at most {:+.2}% of the height over {checked} frames with the feet down",
            100.0 * worst / height
        );
        assert!(
            checked >= 25,
            "{name}: only {checked} frames with the feet down"
        );
        assert!(
            worst.abs() < 0.02 * height,
            "{name}: the mesh's lowest point is {worst:+.3} from the floor (height {height:.3})"
        );
        grounded.push(name);
    }
    assert_eq!(
        grounded,
        ["humanoid.glb", "humanoid_basic.glb", "humanoid_morph.glb"]
    );
}

/// The hand-made take's floor: a 12 cm stage above its origin.
const STAGE: f64 = 12.0;
/// Its leg, hip to ankle along the bones, in centimetres.
const LEG: f32 = 78.0;
/// How high it jumps, in centimetres.
const JUMP: f64 = 15.0;
const TAKE_FRAMES: usize = 120;
const TAKE_FPS: f64 = 60.0;

const HIERARCHY: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 95
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 0 10
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Spine1
    {
      OFFSET 0 0 15
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT Neck
      {
        OFFSET 0 0 20
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT Head
        {
          OFFSET 0 0 10
          CHANNELS 3 Zrotation Xrotation Yrotation
          End Site
          {
            OFFSET 0 0 18
          }
        }
      }
      JOINT LeftShoulder
      {
        OFFSET 3 0 15
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT LeftArm
        {
          OFFSET 14 0 0
          CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT LeftForeArm
          {
            OFFSET 28 0 0
            CHANNELS 3 Zrotation Xrotation Yrotation
            JOINT LeftHand
            {
              OFFSET 25 0 0
              CHANNELS 3 Zrotation Xrotation Yrotation
              End Site
              {
                OFFSET 8 0 0
              }
            }
          }
        }
      }
      JOINT RightShoulder
      {
        OFFSET -3 0 15
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT RightArm
        {
          OFFSET -14 0 0
          CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT RightForeArm
          {
            OFFSET -28 0 0
            CHANNELS 3 Zrotation Xrotation Yrotation
            JOINT RightHand
            {
              OFFSET -25 0 0
              CHANNELS 3 Zrotation Xrotation Yrotation
              End Site
              {
                OFFSET -8 0 0
              }
            }
          }
        }
      }
    }
  }
  JOINT LeftUpLeg
  {
    OFFSET 9 0 -6
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftLeg
    {
      OFFSET 0 0 -40
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT LeftFoot
      {
        OFFSET 0 0 -38
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT LeftToeBase
        {
          OFFSET 0 -12 -6
          CHANNELS 3 Zrotation Xrotation Yrotation
          End Site
          {
            OFFSET 0 -5 0
          }
        }
      }
    }
  }
  JOINT RightUpLeg
  {
    OFFSET -9 0 -6
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT RightLeg
    {
      OFFSET 0 0 -40
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT RightFoot
      {
        OFFSET 0 0 -38
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT RightToeBase
        {
          OFFSET 0 -12 -6
          CHANNELS 3 Zrotation Xrotation Yrotation
          End Site
          {
            OFFSET 0 -5 0
          }
        }
      }
    }
  }
}
";

/// The joints in the order their channels are written (after the root's six).
const TAKE_JOINTS: [&str; 20] = [
    "Spine",
    "Spine1",
    "Neck",
    "Head",
    "LeftShoulder",
    "LeftArm",
    "LeftForeArm",
    "LeftHand",
    "RightShoulder",
    "RightArm",
    "RightForeArm",
    "RightHand",
    "LeftUpLeg",
    "LeftLeg",
    "LeftFoot",
    "LeftToeBase",
    "RightUpLeg",
    "RightLeg",
    "RightFoot",
    "RightToeBase",
];

/// How high the take's feet are off its stage in frame `f`: down for a second (standing, a
/// squat, steps in place with one foot down), then a jump.
fn jump(f: usize) -> f64 {
    if f < 90 {
        0.0
    } else {
        JUMP * (std::f64::consts::PI * (f - 90) as f64 / 29.0)
            .sin()
            .max(0.0)
    }
}

/// Frame `f`'s rotation channels (Z, X, Y degrees) of `joint`. The character's left is +X, up
/// +Z, forward −Y; a negative X rotation swings a thigh forward, a positive one bends a knee.
fn rotation(joint: &str, f: usize) -> [f64; 3] {
    let t = f as f64 / TAKE_FPS;
    let wave = |a: f64| (std::f64::consts::TAU * t + a).sin();
    let bump = |from: usize, frames: usize| {
        if (from..from + frames).contains(&f) {
            (std::f64::consts::PI * (f - from) as f64 / frames as f64).sin()
        } else {
            0.0
        }
    };
    // A squat (frames 30–59, both legs), then a step with each foot (60–74 left, 75–89 right).
    let squat = bump(30, 30);
    let step = |side: &str| bump(if side == "Left" { 60 } else { 75 }, 15);
    let (side, part) = joint
        .strip_prefix("Left")
        .map(|p| ("Left", p))
        .or_else(|| joint.strip_prefix("Right").map(|p| ("Right", p)))
        .unwrap_or(("", joint));
    let sign = if side == "Right" { -1.0 } else { 1.0 };
    match part {
        "UpLeg" => [0.0, -50.0 * squat - 40.0 * step(side), 0.0],
        "Leg" => [
            0.0,
            100.0 * squat + 70.0 * step(side) + 4.0 * bump(90, 30),
            0.0,
        ],
        "Foot" => [0.0, -50.0 * squat - 30.0 * step(side), 0.0],
        "Arm" => [
            sign * (-60.0 + 25.0 * wave(0.0)),
            20.0 * wave(1.0),
            30.0 * wave(2.0),
        ],
        "ForeArm" => [sign * 20.0, 0.0, -sign * (30.0 + 25.0 * wave(0.5))],
        "Spine" => [5.0 * wave(0.3), 8.0 * squat, 0.0],
        _ => [0.0, 0.0, 0.0],
    }
}

/// The take's text with the hips at height `hips_z(f)` above its origin.
fn take_text(hips_z: impl Fn(usize) -> f64) -> String {
    let mut text = format!(
        "{HIERARCHY}MOTION\nFrames: {TAKE_FRAMES}\nFrame Time: {}\n",
        1.0 / TAKE_FPS
    );
    for f in 0..TAKE_FRAMES {
        let t = f as f64 / TAKE_FPS;
        // Walking forward (−Y) at 30 cm/s, swaying, turning a little.
        let mut row = vec![
            6.0 * (std::f64::consts::PI * t).sin(),
            40.0 - 30.0 * t,
            hips_z(f),
        ];
        row.extend([10.0 * (std::f64::consts::PI * t).sin(), 0.0, 0.0]);
        for joint in TAKE_JOINTS {
            row.extend(rotation(joint, f));
        }
        let line: Vec<String> = row.iter().map(|v| format!("{v:.6}")).collect();
        text.push_str(&line.join(" "));
        text.push('\n');
    }
    text
}

/// The hand-made take: its feet on the stage (the lowest foot or toe joint at [`STAGE`]) but
/// while jumping.
fn hand_made_take() -> String {
    let flat = rigpose::bvh::parse(&take_text(|_| 0.0), Path::new("flat.bvh"))
        .unwrap()
        .bvh;
    let low = take_feet(&flat, DVec3::Z);
    take_text(|f| STAGE - low[f] + jump(f))
}

/// Joint world positions of frame `f` of `bvh`, by name.
fn take_joint(bvh: &Bvh, f: usize, name: &str) -> Vec3 {
    let j = bvh.find_joint(name).unwrap_or_else(|| panic!("no {name}"));
    bvh.world_positions(f).unwrap()[j].as_vec3()
}

fn report(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn vec3(v: &Value) -> Vec3 {
    let a: Vec<f32> = (0..3).map(|k| v[k].as_f64().unwrap() as f32).collect();
    Vec3::new(a[0], a[1], a[2])
}

#[test]
fn a_z_up_take_in_centimetres_on_a_stage_is_grounded_and_keeps_its_limbs() {
    let dir = tempfile::tempdir().unwrap();
    let take = dir.path().join("stage.bvh");
    std::fs::write(&take, hand_made_take()).unwrap();
    let bvh = rigpose::bvh::read(&take).unwrap().bvh;
    let feet = take_feet(&bvh, DVec3::Z);
    assert!((feet[10] - STAGE).abs() < 1e-4 && (feet[100] - STAGE - JUMP * 0.8).abs() < 3.0);
    let sample = repo("samples/humanoid.glb");
    let run = |root: Option<&str>| {
        let tag = root.unwrap_or("default");
        let (out, rep) = (
            dir.path().join(format!("{tag}.glb")),
            dir.path().join(format!("{tag}.json")),
        );
        let (out_s, rep_s, take_s, sample_s) = (s(&out), s(&rep), s(&take), s(&sample));
        let mut args = vec!["retarget", &sample_s, "--from", &take_s];
        if let Some(root) = root {
            args.extend(["--root", root]);
        }
        args.extend(["--report", &rep_s, "-o", &out_s, "-q"]);
        ok(&args);
        (rigpose::load(&out).unwrap().rig, report(&rep))
    };
    let (rig, rep) = run(None);
    let frame =
        Quat::from_array([0, 1, 2, 3].map(|k| rep["frame_rotation"][k].as_f64().unwrap() as f32));
    assert!(
        frame.angle_between(Quat::from_rotation_x(-90f32.to_radians())) < 1e-4,
        "Z-up turned into Y-up: {frame:?}"
    );
    let (floor, height) = floor_and_height(&rig);
    // The scale is the legs' ratio, hip to ankle along the bones.
    let rest = world(&rig, &Pose::rest(&rig.skeleton));
    let at = |w: &rigpose::WorldTransforms, name: &str| {
        Vec3::from(w.matrices[node(&rig, name)].translation)
    };
    let leg = (at(&rest, "shin.L") - at(&rest, "thigh.L")).length()
        + (at(&rest, "foot.L") - at(&rest, "shin.L")).length();
    let k = rep["hip_scale"].as_f64().unwrap() as f32;
    let time = |f: usize| (f as f64 / TAKE_FPS) as f32;
    let sampled: Vec<usize> = (0..TAKE_FRAMES).step_by(3).collect();
    let (mut worst, mut down, mut air) = (0.0f32, 0, Vec::new());
    for &f in &sampled {
        let pose = clip_pose(&rig, "stage", time(f));
        let above = lowest_vertex(&rig, &pose) - floor;
        if feet[f] - STAGE < 0.5 {
            // On the stage: the mesh on the floor.
            down += 1;
            if above.abs() > worst.abs() {
                worst = above;
            }
        } else if jump(f) > 0.9 * JUMP {
            // In the air: as high, scaled, as the take's feet.
            air.push((f, above, k * (feet[f] - STAGE) as f32));
        }
    }
    eprintln!(
        "stage take → sample: lowest vertex off the floor by at most {:+.2}% of the height over {down} frames",
        100.0 * worst / height
    );
    assert!(down >= 30, "{down}");
    assert!(worst.abs() < 0.02 * height, "{worst} (height {height})");
    assert!(air.len() >= 3, "{air:?}");
    for (f, above, want) in air {
        assert!(
            (above - want).abs() < 0.25 * want,
            "frame {f}: feet {above:.3} above the floor, the take's scaled {want:.3}"
        );
    }
    assert!(
        (k - leg / LEG).abs() < 1e-3 * k,
        "scale {k}, legs {leg} / {LEG}"
    );
    // Limbs point the way the take's do (turned into Y-up).
    let limbs = [
        (("upper_arm.L", "forearm.L"), ("LeftArm", "LeftForeArm")),
        (("forearm.L", "hand.L"), ("LeftForeArm", "LeftHand")),
        (("upper_arm.R", "forearm.R"), ("RightArm", "RightForeArm")),
        (("forearm.R", "hand.R"), ("RightForeArm", "RightHand")),
        (("thigh.L", "shin.L"), ("LeftUpLeg", "LeftLeg")),
        (("shin.L", "foot.L"), ("LeftLeg", "LeftFoot")),
        (("thigh.R", "shin.R"), ("RightUpLeg", "RightLeg")),
        (("shin.R", "foot.R"), ("RightLeg", "RightFoot")),
    ];
    let mut worst_angle = 0.0f32;
    for &f in &sampled {
        let w = world(&rig, &clip_pose(&rig, "stage", time(f)));
        for ((a, b), (c, d)) in limbs {
            let t = (at(&w, b) - at(&w, a)).normalize();
            let src = (frame * (take_joint(&bvh, f, d) - take_joint(&bvh, f, c))).normalize();
            worst_angle = worst_angle.max(t.dot(src).clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    assert!(
        worst_angle < 3.0,
        "a limb is {worst_angle:.2}° off the take's"
    );

    // The report says where the floors are and how the feet stood.
    let g = &rep["ground"];
    assert_eq!(g["source_floor"]["from"], "take-feet");
    assert!((g["source_floor"]["height"].as_f64().unwrap() - STAGE).abs() < 0.01);
    assert_eq!(g["target_floor"]["from"], "rest-mesh");
    assert!((g["target_floor"]["height"].as_f64().unwrap() as f32 - floor).abs() < 1e-5);
    assert_eq!(vec3(&g["source_up"]), Vec3::Z);
    assert!(g["touching_frames"].as_u64().unwrap() >= 80);
    for key in ["worst_float_fraction", "worst_penetration_fraction"] {
        assert!(g[key].as_f64().unwrap() < 0.02, "{key}: {g}");
    }

    // The path is the take's, scaled and turned; in place, the hips stay over the start; from
    // the origin, the path starts over it. The height is the same in all three.
    let hips = |rig: &Rig, f: usize| at(&world(rig, &clip_pose(rig, "stage", time(f))), "hips");
    let last = TAKE_FRAMES - 1;
    let travel = frame * (take_joint(&bvh, last, "Hips") - take_joint(&bvh, 0, "Hips")) * k;
    let moved = hips(&rig, last) - hips(&rig, 0);
    assert!(
        (moved.xz() - travel.xz()).length() < 1e-3 * height,
        "{moved} vs {travel}"
    );
    let (in_place, rep_in_place) = run(Some("in-place"));
    let (origin, _) = run(Some("origin"));
    assert_eq!(rep_in_place["ground"]["root"], "in-place");
    let start = hips(&rig, 0);
    for f in (0..TAKE_FRAMES).step_by(17) {
        let (a, b, c) = (hips(&rig, f), hips(&in_place, f), hips(&origin, f));
        assert!(
            (b.xz() - start.xz()).length() < 1e-4 * height,
            "in place, frame {f}: {b}"
        );
        assert!(
            (c.xz() - (a.xz() - start.xz())).length() < 1e-4 * height,
            "origin, frame {f}: {c}"
        );
        assert!(
            (a.y - b.y).abs() < 1e-5 && (a.y - c.y).abs() < 1e-5,
            "frame {f}: {a} {b} {c}"
        );
    }
    assert!(moved.xz().length() > 0.2, "the take travels: {moved}");

    // `pose --from` follows the same rule: frame 45 of the take, from the origin, is frame 45 of
    // the clip.
    let posed = dir.path().join("posed.glb");
    ok(&[
        "pose",
        &s(&sample),
        "--from",
        &s(&take),
        "--frame",
        "45",
        "--root",
        "origin",
        "-o",
        &s(&posed),
        "-q",
    ]);
    let single = rigpose::load(&posed).unwrap().rig;
    let (a, b) = (
        world(&single, &Pose::rest(&single.skeleton)),
        world(&origin, &clip_pose(&origin, "stage", time(45))),
    );
    for n in &rig.skins[0].joints {
        let d = Vec3::from(a.matrices[*n].translation) - Vec3::from(b.matrices[*n].translation);
        assert!(d.length() < 1e-4 * height, "{}: {d}", rig.skeleton.name(*n));
    }
}
