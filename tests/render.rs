//! Preview renders compared with committed golden images, and determinism.
//!
//! Goldens live in `tests/golden/render/<case>.png` (256×256, 2×2 supersampling). A pixel
//! differs when one channel differs by more than [`CHANNEL_TOLERANCE`]; a case fails when more
//! than [`PIXEL_TOLERANCE`] of its pixels differ, and then writes `<case>.actual.png` beside the
//! golden. `RIGPOSE_BLESS=1 cargo test --test render` rewrites the goldens.

mod common;

use std::path::Path;

use common::shared_model_files;
use rigpose::gltf_io::load;
use rigpose::pose_file::parse_pose;
use rigpose::render::{render, CameraSpec, Projection, RenderOptions, View, DEFAULT_FOV_DEG};
use rigpose::{Pose, Rig};

const CHANNEL_TOLERANCE: u8 = 2;
const PIXEL_TOLERANCE: f64 = 0.001;

fn manifest() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn options(view: View, projection: Projection) -> RenderOptions {
    RenderOptions {
        width: 256,
        height: 256,
        ssaa: 2,
        camera: CameraSpec::view(view, projection),
        ..RenderOptions::default()
    }
}

fn perspective() -> Projection {
    Projection::Perspective {
        fov_deg: DEFAULT_FOV_DEG,
    }
}

fn posed(rig: &Rig, pose_name: &str) -> Pose {
    if pose_name == "rest" {
        return Pose::rest(&rig.skeleton);
    }
    let path = manifest()
        .join("samples/poses")
        .join(format!("{pose_name}.json"));
    let text = std::fs::read_to_string(&path).unwrap();
    let name = path.display().to_string();
    parse_pose(&name, &text)
        .unwrap()
        .to_edits(&name)
        .unwrap()
        .apply(rig)
        .unwrap()
}

/// Compares `png` with the golden of `case`, or writes it when blessing.
#[track_caller]
fn assert_golden(case: &str, png: &[u8]) {
    let dir = manifest().join("tests/golden/render");
    let golden_path = dir.join(format!("{case}.png"));
    let actual_path = dir.join(format!("{case}.actual.png"));
    if std::env::var_os("RIGPOSE_BLESS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(&golden_path, png).unwrap();
        let _ = std::fs::remove_file(&actual_path);
        return;
    }
    let Ok(golden) = image::open(&golden_path) else {
        std::fs::write(&actual_path, png).unwrap();
        panic!(
            "{case}: no golden at {} (RIGPOSE_BLESS=1 writes it)",
            golden_path.display()
        );
    };
    let golden = golden.to_rgba8();
    let actual = image::load_from_memory(png).unwrap().to_rgba8();
    assert_eq!(golden.dimensions(), actual.dimensions(), "{case}: size");
    let mut first = None;
    let mut differing = 0usize;
    for (x, y, g) in golden.enumerate_pixels() {
        let a = actual.get_pixel(x, y);
        if g.0
            .iter()
            .zip(a.0)
            .any(|(&g, a)| g.abs_diff(a) > CHANNEL_TOLERANCE)
        {
            differing += 1;
            first.get_or_insert((x, y, g.0, a.0));
        }
    }
    let total = (golden.width() * golden.height()) as usize;
    if differing as f64 > PIXEL_TOLERANCE * total as f64 {
        std::fs::write(&actual_path, png).unwrap();
        let (x, y, g, a) = first.unwrap();
        panic!(
            "{case}: {differing} of {total} pixels differ (first at ({x}, {y}): golden {g:?}, actual {a:?}); wrote {}",
            actual_path.display()
        );
    }
    let _ = std::fs::remove_file(&actual_path);
}

fn render_png(rig: &Rig, pose: &Pose, options: &RenderOptions) -> Vec<u8> {
    render(rig, pose, options).unwrap().encode_png().unwrap()
}

#[test]
fn the_sample_in_its_poses_matches_the_goldens() {
    let rig = load(&manifest().join("samples/humanoid.glb")).unwrap().rig;
    let cases = [
        ("rest", View::Front),
        ("rest", View::ThreeQuarter),
        ("wave", View::Front),
        ("wave", View::ThreeQuarter),
        ("crouch", View::ThreeQuarter),
        ("walk-mid", View::ThreeQuarter),
    ];
    for (pose_name, view) in cases {
        let pose = posed(&rig, pose_name);
        let view_name = if view == View::Front {
            "front"
        } else {
            "three-quarter"
        };
        let png = render_png(&rig, &pose, &options(view, perspective()));
        assert_golden(&format!("humanoid_{pose_name}_{view_name}"), &png);
    }
    // The overlays, once.
    let overlays = RenderOptions {
        skeleton: true,
        grid: true,
        ..options(View::ThreeQuarter, perspective())
    };
    assert_golden(
        "humanoid_crouch_overlays",
        &render_png(&rig, &posed(&rig, "crouch"), &overlays),
    );
}

#[test]
fn the_shared_rigs_match_the_goldens() {
    for path in shared_model_files() {
        let rig = load(&path).unwrap().rig;
        let pose = Pose::rest(&rig.skeleton);
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let three_quarter = render_png(&rig, &pose, &options(View::ThreeQuarter, perspective()));
        assert_golden(&format!("{stem}_three-quarter"), &three_quarter);
        // The orthographic front view shows the silhouette as the baked mesh projects.
        let front = render_png(&rig, &pose, &options(View::Front, Projection::Orthographic));
        assert_golden(&format!("{stem}_front_ortho"), &front);
    }
}

#[test]
fn renders_are_byte_identical_across_runs_and_thread_counts() {
    let rig = load(&manifest().join("samples/humanoid.glb")).unwrap().rig;
    let pose = posed(&rig, "wave");
    let options = RenderOptions {
        width: 200,
        height: 150,
        skeleton: true,
        grid: true,
        ..options(View::ThreeQuarter, perspective())
    };
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| render_png(&rig, &pose, &options))
    };
    let one = on(1);
    assert_eq!(one, on(1), "two runs on one thread");
    assert_eq!(one, on(2), "one thread and two");
    assert_eq!(one, on(3), "one thread and three");
}
