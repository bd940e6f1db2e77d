//! Preview renders compared with committed golden images, and determinism.
//!
//! Goldens live in `tests/golden/render/<case>.png` (256×256, 2×2 supersampling) and go through
//! `rigpose::assert_golden`: pixelmatch's measure at threshold 0.1, at most
//! [`PIXEL_PERCENT`] % of the pixels may differ; a failure writes `<case>.actual.png` and
//! `<case>.diff.png` beside the golden. `RIGPOSE_BLESS=1 cargo test --test render` rewrites them.

mod common;

use std::path::Path;

use common::fixture_model_files;
use rigpose::load;
use rigpose::parse_pose;
use rigpose::PoseEdits;
use rigpose::{render, CameraSpec, Projection, RenderOptions, View};
use rigpose::{Pose, Rig};

const PIXEL_PERCENT: f64 = 0.1;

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
        fov_deg: Projection::DEFAULT_FOV_DEG,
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
    PoseEdits::from(parse_pose(&name, &text).unwrap())
        .apply(rig)
        .unwrap()
}

/// Compares a render with the golden of `case` through the library's golden assertion
/// (pixelmatch measure; `RIGPOSE_BLESS=1` writes the golden).
#[track_caller]
fn assert_golden(case: &str, pixmap: &tiny_skia::Pixmap) {
    let golden = manifest().join(format!("tests/golden/render/{case}.png"));
    let tolerance = rigpose::Tolerance {
        max_diff_percent: Some(PIXEL_PERCENT),
        ..Default::default()
    };
    rigpose::assert_golden(pixmap, golden, tolerance);
}

fn render_pixmap(rig: &Rig, pose: &Pose, options: &RenderOptions) -> tiny_skia::Pixmap {
    render(rig, pose, options).unwrap().pixmap
}

fn render_png(rig: &Rig, pose: &Pose, options: &RenderOptions) -> Vec<u8> {
    render_pixmap(rig, pose, options).encode_png().unwrap()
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
        let image = render_pixmap(&rig, &pose, &options(view, perspective()));
        assert_golden(&format!("humanoid_{pose_name}_{view_name}"), &image);
    }
    // The overlays, once.
    let overlays = RenderOptions {
        skeleton: true,
        grid: true,
        ..options(View::ThreeQuarter, perspective())
    };
    assert_golden(
        "humanoid_crouch_overlays",
        &render_pixmap(&rig, &posed(&rig, "crouch"), &overlays),
    );
}

#[test]
fn the_fixture_rigs_match_the_goldens() {
    for path in fixture_model_files() {
        let rig = load(&path).unwrap().rig;
        let pose = Pose::rest(&rig.skeleton);
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let three_quarter = render_pixmap(&rig, &pose, &options(View::ThreeQuarter, perspective()));
        assert_golden(&format!("{stem}_three-quarter"), &three_quarter);
        // The orthographic front view shows the silhouette as the baked mesh projects.
        let front = render_pixmap(&rig, &pose, &options(View::Front, Projection::Orthographic));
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

#[test]
fn a_render_that_takes_the_rig_draws_the_same_bytes() {
    // `render_owned` lets go of the bind-pose vertices before the triangles are set up; the
    // image must not notice, with the grid on the rest floor (which reads them) and without.
    let mut models = fixture_model_files();
    models.push(manifest().join("samples/humanoid.glb"));
    for path in models {
        let rig = load(&path).unwrap().rig;
        let pose = Pose::rest(&rig.skeleton);
        for grid in [false, true] {
            let options = RenderOptions {
                width: 96,
                height: 80,
                grid,
                skeleton: grid,
                ..options(View::ThreeQuarter, perspective())
            };
            let borrowed = render_png(&rig, &pose, &options);
            let owned = rigpose::render_owned(rig.clone(), &pose, &options)
                .unwrap()
                .pixmap
                .encode_png()
                .unwrap();
            assert!(borrowed == owned, "{} (grid {grid})", path.display());
        }
    }
}

/// [`common::wide_bvh`]'s take (a root with `n` children around it) drawn as the CLI draws a
/// take: one skin over every joint, the first frame.
fn wide_take(n: usize) -> (Rig, Pose) {
    let text = common::wide_bvh(n);
    let take = rigpose::bvh::parse(&text, Path::new("wide.bvh"))
        .unwrap()
        .bvh;
    let bvh = take.to_skeleton();
    let pose = take.pose(&bvh, 0).unwrap();
    let joints: Vec<usize> = (0..bvh.skeleton.len()).collect();
    let mut rig = Rig::from_skeleton(bvh.skeleton);
    rig.skins.push(rigpose::Skin {
        name: "bvh".into(),
        inverse_bind: vec![glam::Affine3A::IDENTITY; joints.len()],
        root: rig.skeleton.common_ancestor(&joints),
        joints,
    });
    (rig, pose)
}

#[test]
fn a_wide_skeleton_draws_in_time_linear_in_its_bones() {
    // One stroked path of every bone cost the square of the bones where they cross at the root
    // (30 000 children of a BVH root took 9 s in release); the overlay is now stroked in paths
    // of a bounded number of bones. Framed on the root, the children's discs fall outside the
    // picture and the bones, clipped to a band around it, are what the time is spent on.
    let options = RenderOptions {
        width: 48,
        height: 48,
        ssaa: 1,
        skeleton: true,
        framing: Some(rigpose::Bounds {
            min: glam::Vec3::new(-0.1, 0.9, -0.1),
            max: glam::Vec3::new(0.1, 1.1, 0.1),
        }),
        ..RenderOptions::default()
    };
    common::assert_linear("bones of one root", 1_000, wide_take, |(rig, pose)| {
        let image = render_pixmap(rig, pose, &options);
        // The bones radiate from the root over the whole picture: every quadrant is mostly
        // bone colour (left, right or centre).
        let bone = |p: &tiny_skia::PremultipliedColorU8| {
            [
                rigpose::LEFT_BONE,
                rigpose::RIGHT_BONE,
                rigpose::CENTRE_BONE,
            ]
            .iter()
            .any(|c| {
                [p.red(), p.green(), p.blue()]
                    .iter()
                    .zip(c)
                    .all(|(a, b)| a.abs_diff(*b) <= 60)
            })
        };
        for (qx, qy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let count = (0..24 * 24)
                .filter(|k| {
                    let (x, y) = (qx * 24 + k % 24, qy * 24 + k / 24);
                    bone(&image.pixels()[y * 48 + x])
                })
                .count();
            assert!(
                count > 24 * 24 / 2,
                "quadrant ({qx}, {qy}): {count} bone pixels"
            );
        }
    });
}

/// The pixel at `(x, y)` of a pixmap, premultiplied RGBA.
fn rgba_at(p: &tiny_skia::Pixmap, x: u32, y: u32) -> [u8; 4] {
    let c = p.pixel(x, y).unwrap();
    [c.red(), c.green(), c.blue(), c.alpha()]
}

/// The lowest image row holding a pixel other than the top-left corner's (the background).
fn lowest_drawn_row(p: &tiny_skia::Pixmap) -> u32 {
    let bg = rgba_at(p, 0, 0);
    (0..p.height())
        .rev()
        .find(|&y| (0..p.width()).any(|x| rgba_at(p, x, y) != bg))
        .expect("something is drawn")
}

#[test]
fn the_grid_lies_on_the_rest_floor_and_a_lifted_character_floats_above_it() {
    let rig = load(&manifest().join("samples/humanoid.glb")).unwrap().rig;
    let rest = Pose::rest(&rig.skeleton);
    let mut world = rigpose::WorldTransforms::new(&rig.skeleton);
    rigpose::forward_kinematics(&rig.skeleton, &rest, &mut world);
    let bounds = rigpose::posed_bounds(&rig, &world).unwrap();
    let height = bounds.max.y - bounds.min.y;
    assert_eq!(rigpose::rest_floor(&rig), Some(bounds.min.y));
    // Every root node up by a fifth of the height.
    let mut lifted = rest.clone();
    for i in 0..rig.skeleton.len() {
        if rig.skeleton.parent(i).is_none() {
            lifted.locals[i].translation.y += 0.2 * height;
        }
    }
    let framed = RenderOptions {
        width: 128,
        height: 128,
        ssaa: 1,
        grid: true,
        // The shadow fades as the feet rise (tested below); here the grid alone.
        shadow: false,
        ..options(View::ThreeQuarter, perspective())
    };
    // Framed on its own, the lifted character's render takes in the floor under it: the grid
    // shows well below its feet.
    let auto = render(&rig, &lifted, &framed).unwrap();
    let with = |grid: bool, floor: rigpose::PreviewFloor| RenderOptions {
        grid,
        floor,
        camera: CameraSpec::Fixed(auto.camera),
        ..framed.clone()
    };
    let on = |floor, pose: &Pose| render_pixmap(&rig, pose, &with(true, floor));
    let bare = |pose: &Pose| render_pixmap(&rig, pose, &with(false, Default::default()));
    let (bare_rest, bare_lifted) = (bare(&rest), bare(&lifted));
    let bg = rgba_at(&bare_rest, 0, 0);
    // Where neither pose covers the image, the grid on the rest floor is drawn the same: it did
    // not follow the character up. On the pose's floor, it does.
    let grid_moves = |floor| {
        let (a, b) = (on(floor, &rest), on(floor, &lifted));
        let (mut grid_pixels, mut moved) = (0, 0);
        for y in 0..128 {
            for x in 0..128 {
                if rgba_at(&bare_rest, x, y) != bg || rgba_at(&bare_lifted, x, y) != bg {
                    continue;
                }
                grid_pixels += usize::from(rgba_at(&a, x, y) != bg);
                moved += usize::from(rgba_at(&a, x, y) != rgba_at(&b, x, y));
            }
        }
        assert!(grid_pixels > 200, "{floor:?}: {grid_pixels} grid pixels");
        (moved, b)
    };
    let (moved, grid_lifted) = grid_moves(rigpose::PreviewFloor::Rest);
    assert_eq!(moved, 0, "pixels of the grid that moved with the character");
    let (moved, _) = grid_moves(rigpose::PreviewFloor::Pose);
    assert!(
        moved > 100,
        "the pose's floor follows the character: {moved} pixels"
    );
    // The contact shadow darkens the floor under the feet at rest, and fades as they rise.
    let shadow = |pose: &Pose| {
        let shaded = RenderOptions {
            shadow: true,
            ..with(true, Default::default())
        };
        let (on, off) = (
            render_pixmap(&rig, pose, &shaded),
            on(Default::default(), pose),
        );
        let mut darker = 0u64;
        for y in 0..128 {
            for x in 0..128 {
                if rgba_at(&bare_rest, x, y) == bg && rgba_at(&bare_lifted, x, y) == bg {
                    darker += u64::from(rgba_at(&off, x, y)[0] - rgba_at(&on, x, y)[0]);
                }
            }
        }
        darker
    };
    let (at_rest, up) = (shadow(&rest), shadow(&lifted));
    assert!(at_rest > 200, "the shadow at rest: {at_rest}");
    assert!(2 * up < at_rest, "lifted {up} against {at_rest} at rest");
    // The feet stand above where they stood at rest, on the floor: a gap of background rows.
    let (feet_rest, feet_lifted) = (lowest_drawn_row(&bare_rest), lowest_drawn_row(&bare_lifted));
    assert!(
        feet_rest >= feet_lifted + 8,
        "feet at row {feet_lifted}, on the floor at row {feet_rest}"
    );
    assert!(
        lowest_drawn_row(&grid_lifted) > feet_rest,
        "the grid reaches below the floor contact"
    );
}

#[test]
fn the_skeleton_shows_the_characters_left_in_blue_and_its_right_in_red() {
    let rig = load(&manifest().join("samples/humanoid.glb")).unwrap().rig;
    let near = |p: [u8; 4], c: [u8; 4]| (0..3).all(|i| p[i].abs_diff(c[i]) <= 40);
    // From the front the character's left is on the image's right; from the back, on its left.
    for (view, left_on_right) in [(View::Front, true), (View::Back, false)] {
        let options = RenderOptions {
            skeleton: true,
            ssaa: 1,
            ..options(view, Projection::Orthographic)
        };
        let image = render_pixmap(&rig, &Pose::rest(&rig.skeleton), &options);
        // [colour][image half]: pixels of each bone colour in the left and right halves.
        let mut count = [[0usize; 2]; 3];
        for y in 0..image.height() {
            for x in 0..image.width() {
                let p = rgba_at(&image, x, y);
                let half = usize::from(x >= image.width() / 2);
                count[0][half] += usize::from(near(p, rigpose::LEFT_BONE));
                count[1][half] += usize::from(near(p, rigpose::RIGHT_BONE));
                // The spine is a thin vertical line, blended with what is under it: amber.
                count[2][half] += usize::from(p[0] > 180 && p[1] > 140 && p[2] < 120);
            }
        }
        let (own, other) = if left_on_right { (1, 0) } else { (0, 1) };
        let [left, right, centre] = count;
        assert!(left[own] > 100, "{view:?}: {count:?}");
        assert!(right[other] > 100, "{view:?}: {count:?}");
        assert!(left[other] * 20 <= left[own], "{view:?}: {count:?}");
        assert!(right[own] * 20 <= right[other], "{view:?}: {count:?}");
        assert!(centre[0] + centre[1] > 50, "{view:?}: the spine, {count:?}");
    }
}

#[test]
fn the_default_soft_pins_are_not_marked_as_goals() {
    let rig = load(&manifest().join("samples/humanoid.glb")).unwrap().rig;
    let text =
        r#"{"version": 1, "ik": {"targets": [{"joint": "hand.L", "position": [0.3, 1.4, 0.3]}]}}"#;
    let edits = PoseEdits::from(parse_pose("one-hand.json", text).unwrap());
    let (_, ik) = edits.apply_with_ik(&rig).unwrap();
    let ik = ik.unwrap();
    let kinds: Vec<&str> = ik.goals.iter().map(|g| g.kind).collect();
    // The other hand and the feet are held.
    assert!(
        kinds.iter().filter(|k| **k == "soft pin").count() >= 3,
        "{kinds:?}"
    );
    // The one target: its ring and the position reached; nothing on the held ends.
    let markers = ik.markers();
    assert_eq!(markers.len(), 2, "{markers:?}");
    assert_eq!(markers[0].position, glam::Vec3::new(0.3, 1.4, 0.3));
}

/// The mean position of the pixels unlike the top-left corner's, and how many there are.
fn drawn_centre(p: &tiny_skia::Pixmap) -> (f32, f32, usize) {
    let bg = rgba_at(p, 0, 0);
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0);
    for y in 0..p.height() {
        for x in 0..p.width() {
            if rgba_at(p, x, y) != bg {
                (sx, sy, n) = (sx + x as f32, sy + y as f32, n + 1);
            }
        }
    }
    (sx / n.max(1) as f32, sy / n.max(1) as f32, n)
}

#[test]
fn follow_framing_keeps_a_travelling_character_centred_at_one_size() {
    let rig = load(&manifest().join("samples/humanoid.glb")).unwrap().rig;
    // The character walks 1.5 m sideways in three steps, and raises its arms on the way
    // (a wider pose in the middle frame).
    let wave = posed(&rig, "wave");
    let poses: Vec<Pose> = [(0.0, false), (0.75, true), (1.5, false)]
        .iter()
        .map(|&(x, waving)| {
            let mut p = if waving {
                wave.clone()
            } else {
                Pose::rest(&rig.skeleton)
            };
            for i in 0..rig.skeleton.len() {
                if rig.skeleton.parent(i).is_none() {
                    p.locals[i].translation.x += x;
                }
            }
            p
        })
        .collect();
    let options = RenderOptions {
        width: 64,
        height: 64,
        ssaa: 1,
        ..options(View::Front, Projection::Orthographic)
    };
    let frames = |framing| rigpose::render_poses(&rig, &poses, &options, framing).unwrap();
    let follow = frames(rigpose::Framing::Follow);
    let centres: Vec<_> = follow.iter().map(|r| drawn_centre(&r.pixmap)).collect();
    // The rest poses, first and last, draw the same pixels: one size, the character in the
    // same place.
    assert_eq!(
        follow[0].pixmap.data(),
        follow[2].pixmap.data(),
        "{centres:?}"
    );
    assert!((centres[1].0 - centres[0].0).abs() < 2.0, "{centres:?}");
    // Framed as a clip, the character crosses the picture; framed frame by frame, the wider
    // pose is drawn smaller.
    let clip: Vec<_> = frames(rigpose::Framing::Clip)
        .iter()
        .map(|r| drawn_centre(&r.pixmap))
        .collect();
    assert!(clip[2].0 - clip[0].0 > 20.0, "{clip:?}");
    let each: Vec<_> = frames(rigpose::Framing::Frame)
        .iter()
        .map(|r| drawn_centre(&r.pixmap))
        .collect();
    assert!(each[1].2 < each[0].2, "{each:?}");
    assert!(centres[1].2 > each[1].2, "{centres:?} {each:?}");
}
