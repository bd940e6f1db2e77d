//! `rigpose diff` and `rigpose check`: exit codes, counts, the bless → pass → fail cycle,
//! partitions and reports.

mod common;

use std::path::{Path, PathBuf};

use common::rigpose;
use rigpose::Rgba;

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb")
}

fn solid(w: u32, h: u32, c: [u8; 4]) -> Rgba {
    Rgba {
        width: w,
        height: h,
        pixels: c
            .iter()
            .copied()
            .cycle()
            .take((w * h * 4) as usize)
            .collect(),
    }
}

#[test]
fn diff_exit_codes_counts_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c, small) = (
        dir.path().join("a.png"),
        dir.path().join("b.png"),
        dir.path().join("c.png"),
        dir.path().join("s.png"),
    );
    let white = solid(40, 30, [255, 255, 255, 255]);
    white.write_png(&a).unwrap();
    white.write_png(&b).unwrap();
    let mut changed = white.clone();
    for y in 10..14 {
        for x in 5..15 {
            let i = ((y * 40 + x) * 4) as usize;
            changed.pixels[i..i + 4].copy_from_slice(&[200, 0, 0, 255]);
        }
    }
    changed.write_png(&c).unwrap();
    solid(20, 30, [255, 255, 255, 255])
        .write_png(&small)
        .unwrap();
    assert_eq!(rigpose(&["diff", &s(&a), &s(&b)]).0, 0);
    let out = dir.path().join("d.png");
    let (code, stdout, _) = rigpose(&["diff", &s(&a), &s(&c), "--json", "-o", &s(&out)]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["diff_pixels"], 40);
    assert_eq!(v["match"], false);
    assert_eq!(v["width"], 40);
    let d = Rgba::read(&out).unwrap();
    assert_eq!(
        &d.pixels[((11 * 40 + 7) * 4) as usize..][..4],
        &[255, 0, 0, 255]
    );
    assert_eq!(
        rigpose(&["diff", &s(&a), &s(&c), "--max-diff-pixels", "40"]).0,
        0
    );
    assert_eq!(
        rigpose(&["diff", &s(&a), &s(&c), "--max-diff-percent", "4"]).0,
        0,
        "40 of 1200 is 3.3%"
    );
    let (code, stdout, _) = rigpose(&["diff", &s(&a), &s(&small)]);
    assert_eq!(code, 1);
    assert!(stdout.contains("differ in size"), "{stdout}");
    let (code, _, stderr) = rigpose(&["diff", &s(&a), "/nonexistent.png"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("/nonexistent.png"), "{stderr}");
}

fn manifest(dir: &Path, cases: &[(&str, &str)]) -> PathBuf {
    let mut text = String::from("[defaults]\nsize = [64, 64]\nssaa = 1\n");
    for (name, view) in cases {
        text += &format!("\n[[case]]\nname = \"{name}\"\nmodel = {:?}\ngolden = \"golden/{name}.png\"\nview = \"{view}\"\n", s(&sample()));
    }
    let path = dir.join("check.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn bless_then_pass_then_fail_with_actual_and_diff_images() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest(
        dir.path(),
        &[("front", "front"), ("side", "left"), ("top", "top")],
    );
    let out = dir.path().join("out");
    let args = |extra: &[&str]| {
        let mut v = vec!["check".to_string(), s(&m), "--out".into(), s(&out)];
        v.extend(extra.iter().map(|e| e.to_string()));
        v
    };
    let run = |extra: &[&str]| {
        let a = args(extra);
        rigpose(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let (code, stdout, _) = run(&[]);
    assert_eq!(code, 1, "missing goldens fail");
    assert!(stdout.contains("run with --bless"), "{stdout}");
    let (code, stdout, _) = run(&["--bless"]);
    assert_eq!(code, 0, "{stdout}");
    assert_eq!(stdout.matches("blessed ").count(), 3);
    let golden = dir.path().join("golden/front.png");
    let before = std::fs::read(&golden).unwrap();
    let (code, stdout, _) = run(&[]);
    assert_eq!(code, 0, "{stdout}");
    assert!(stdout.contains("3 passed"), "{stdout}");
    // Blessing again touches nothing that passes.
    let (_, stdout, _) = run(&["--bless"]);
    assert!(!stdout.contains("blessed "), "{stdout}");
    assert_eq!(std::fs::read(&golden).unwrap(), before);
    // Damage one golden: that case fails and names its ACTUAL and DIFF images.
    let mut g = Rgba::read(&golden).unwrap();
    for p in g.pixels.chunks_mut(4).take(200) {
        p.copy_from_slice(&[0, 0, 255, 255]);
    }
    g.write_png(&golden).unwrap();
    let junit = dir.path().join("junit.xml");
    let (code, stdout, _) = run(&["--junit", &s(&junit), "--json"]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["failed"], 1);
    assert_eq!(v["passed"], 2);
    let failing = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["status"] == "fail")
        .unwrap();
    assert_eq!(failing["name"], "front");
    assert!(Path::new(failing["actual"].as_str().unwrap()).exists());
    assert!(Path::new(failing["diff"].as_str().unwrap()).exists());
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains("tests=\"3\" failures=\"1\""), "{xml}");
    assert_eq!(xml.matches("<testcase").count(), 3);
    assert_eq!(xml.matches("<failure").count(), 1);
    // --filter and --partition select subsets; the partitions together cover every case once.
    let (_, stdout, _) = run(&["--filter", "si", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["cases"].as_array().unwrap().len(), 1);
    let mut names = Vec::new();
    for k in 1..=2 {
        let part = format!("hash:{k}/2");
        let (_, stdout, _) = run(&["--partition", &part, "--json"]);
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        names.extend(
            v["cases"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c["name"].as_str().unwrap().to_string()),
        );
    }
    names.sort();
    assert_eq!(names, vec!["front", "side", "top"]);
}

#[test]
fn a_bad_manifest_is_exit_2_with_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("bad.toml");
    std::fs::write(
        &m,
        "[defaults]\nsize = [64, 64]\n\n[[case]]\nname = \"x\"\nmodle = \"a.glb\"\n",
    )
    .unwrap();
    let (code, _, stderr) = rigpose(&["check", &s(&m)]);
    assert_eq!(code, 2);
    assert!(
        stderr
            .contains("bad.toml:6:1: unknown key \"modle\" in case \"x\"; did you mean \"model\"?"),
        "{stderr}"
    );
    std::fs::write(
        &m,
        "[[case]]\nname = \"x\"\nmodel = \"a.glb\"\ngolden = \"g.png\"\nview = \"sideways\"\n",
    )
    .unwrap();
    let (code, _, stderr) = rigpose(&["check", &s(&m)]);
    assert_eq!(code, 2);
    assert!(stderr.contains("unknown view"), "{stderr}");
}

#[test]
fn manifests_with_no_cases_bad_numbers_or_goldens_outside_are_refused_with_their_place() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.toml");
    let case = |extra: &str| {
        format!(
            "[[case]]\nname = \"x\"\nmodel = {:?}\ngolden = \"g/x.png\"\n{extra}\n",
            s(&sample())
        )
    };
    let cases: Vec<(String, &str)> = vec![
        ("[defaults]\nsize = [64, 64]\n".into(), "has no [[case]]"),
        (
            case("size = [1, 2, 3]"),
            "case \"x\": size must be [width, height]: two numbers, not 3",
        ),
        (
            case("max_diff_percent = nan"),
            "max_diff_percent NaN must be a finite number >= 0",
        ),
        (
            case("threshold = inf"),
            "threshold inf must be between 0 and 1",
        ),
        (case("fov = nan"), "the field of view"),
        (
            format!(
                "[[case]]\nname = \"x\"\nmodel = \"a.glb\"\ngolden = {:?}\n",
                s(&dir.path().join("abs/g.png"))
            ),
            "must be a relative path inside the manifest's folder",
        ),
        (
            "[[case]]\nname = \"x\"\nmodel = \"a.glb\"\ngolden = \"../up/g.png\"\n".into(),
            "golden ../up/g.png: must be a relative path inside",
        ),
    ];
    for (text, needle) in cases {
        std::fs::write(&m, &text).unwrap();
        for extra in [&[][..], &["--bless"][..]] {
            let mut args = vec!["check", m.to_str().unwrap()];
            args.extend_from_slice(extra);
            let (code, _, stderr) = rigpose(&args);
            assert_eq!(code, 2, "{text}: {stderr}");
            assert_eq!(stderr.lines().count(), 1, "{stderr}");
            assert!(
                stderr.starts_with("rigpose: error: ")
                    && stderr.contains("m.toml")
                    && stderr.contains(needle),
                "{needle:?} not in {stderr}"
            );
        }
    }
    // --bless wrote nothing anywhere: no folders beside the manifest or at the absolute path.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("m.toml")]);
}

#[test]
fn an_error_case_is_reported_and_the_other_cases_still_run() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("check.toml");
    std::fs::write(
        &m,
        format!(
            "[defaults]\nsize = [32, 32]\nssaa = 1\n\n[[case]]\nname = \"broken\"\nmodel = \"missing.glb\"\ngolden = \"g/broken.png\"\n\n[[case]]\nname = \"good\"\nmodel = {:?}\ngolden = \"g/good.png\"\n",
            s(&sample())
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let (code, stdout, _) = rigpose(&["check", &s(&m), "--bless", "--out", &s(&out), "--json"]);
    assert_eq!(code, 2, "a case that cannot run is an error: {stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["errors"], 1);
    assert_eq!(v["blessed"], 1);
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    assert_eq!(cases[0]["status"], "error");
    let message = cases[0]["message"].as_str().unwrap();
    assert!(message.contains("missing.glb"), "{message}");
    assert!(dir.path().join("g/good.png").exists());
}

#[test]
fn diff_refuses_bad_numbers_and_reports_a_size_mismatch_with_the_documented_fields() {
    let dir = tempfile::tempdir().unwrap();
    let (a, small) = (dir.path().join("a.png"), dir.path().join("s.png"));
    solid(40, 30, [255; 4]).write_png(&a).unwrap();
    solid(20, 30, [255; 4]).write_png(&small).unwrap();
    for (option, value, needle) in [
        (
            "--max-diff-percent",
            "nan",
            "--max-diff-percent NaN: must be a finite number >= 0",
        ),
        (
            "--max-diff-percent",
            "-1",
            "--max-diff-percent -1: must be a finite number >= 0",
        ),
        (
            "--threshold",
            "nan",
            "--threshold NaN: must be between 0 and 1",
        ),
        ("--threshold", "2", "--threshold 2: must be between 0 and 1"),
    ] {
        let (code, _, stderr) = rigpose(&["diff", &s(&a), &s(&a), option, value]);
        assert_eq!(code, 2, "{option} {value}: {stderr}");
        assert!(stderr.contains(needle), "{needle:?} not in {stderr}");
    }
    let (code, stdout, _) = rigpose(&["diff", &s(&a), &s(&small), "--json"]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "width",
        "height",
        "diff_pixels",
        "aa_pixels",
        "diff_percent",
        "max_delta",
        "ignored_pixels",
    ] {
        assert!(v[key].is_null(), "{key} is not measured across sizes: {v}");
    }
    assert_eq!(v["match"], false);
    assert_eq!(v["expected_size"], serde_json::json!([40, 30]));
    assert_eq!(v["actual_size"], serde_json::json!([20, 30]));
    assert!(v["reason"].as_str().unwrap().contains("differ in size"));
    let (_, stdout, _) = rigpose(&["diff", &s(&a), &s(&a), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(
        (v["match"].clone(), v["reason"].clone()),
        (true.into(), serde_json::Value::Null)
    );
}

#[test]
fn assert_golden_into_a_missing_folder_fails_clearly_and_leaves_the_render_there() {
    let dir = tempfile::tempdir().unwrap();
    let golden = dir.path().join("not/yet/x.png");
    let pixmap = tiny_skia::Pixmap::new(4, 4).unwrap();
    let message =
        std::panic::catch_unwind(|| rigpose::assert_golden(&pixmap, &golden, Default::default()))
            .unwrap_err();
    let message = message.downcast_ref::<String>().unwrap();
    assert!(message.starts_with("no golden at "), "{message}");
    assert!(message.contains("RIGPOSE_BLESS=1"), "{message}");
    assert!(dir.path().join("not/yet/x.actual.png").exists());
}

#[test]
fn diff_leaves_out_ignored_rectangles_and_masks_and_small_channel_changes() {
    let dir = tempfile::tempdir().unwrap();
    let (a, c, mask) = (
        dir.path().join("a.png"),
        dir.path().join("c.png"),
        dir.path().join("mask.png"),
    );
    let white = solid(40, 30, [255, 255, 255, 255]);
    white.write_png(&a).unwrap();
    let mut changed = white.clone();
    let mut m = solid(40, 30, [0, 0, 0, 255]);
    for y in 10..14 {
        for x in 5..15 {
            let i = ((y * 40 + x) * 4) as usize;
            changed.pixels[i..i + 4].copy_from_slice(&[200, 0, 0, 255]);
            m.pixels[i + 3] = 0;
        }
    }
    changed.write_png(&c).unwrap();
    m.write_png(&mask).unwrap();
    let json = |extra: &[&str]| {
        let mut args = vec!["diff", a.to_str().unwrap(), c.to_str().unwrap(), "--json"];
        args.extend_from_slice(extra);
        let (code, stdout, stderr) = rigpose(&args);
        let v: serde_json::Value = serde_json::from_str(&stdout)
            .unwrap_or_else(|_| serde_json::json!({ "stderr": stderr }));
        (code, v)
    };
    let (code, v) = json(&["--ignore", "5,10,10,4"]);
    assert_eq!(
        (
            code,
            v["diff_pixels"].as_u64(),
            v["ignored_pixels"].as_u64()
        ),
        (0, Some(0), Some(40)),
        "{v}"
    );
    // One row of the block left uncovered: exactly its 10 pixels count.
    let (code, v) = json(&["--ignore", "5,10,10,3"]);
    assert_eq!((code, v["diff_pixels"].as_u64()), (1, Some(10)), "{v}");
    let (code, v) = json(&["--mask", mask.to_str().unwrap()]);
    assert_eq!((code, v["ignored_pixels"].as_u64()), (0, Some(40)), "{v}");
    // 200,0,0 against white: channels differ by 55 and 255.
    assert_eq!(json(&["--max-channel-delta", "254"]).0, 1);
    assert_eq!(json(&["--max-channel-delta", "255"]).0, 0);
    let (code, _, stderr) = rigpose(&["diff", &s(&a), &s(&c), "--ignore", "35,0,10,1"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--ignore 35,0,10,1: [35, 0, 10, 1] must have a positive width and height and lie inside the 40x30 image"), "{stderr}");
    let (code, _, stderr) = rigpose(&["diff", &s(&a), &s(&c), "--ignore", "1,2,3"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("X,Y,W,H"), "{stderr}");
}

#[test]
fn a_case_mask_hides_exactly_its_region_and_bad_masks_are_refused_with_their_place() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.toml");
    let write = |extra: &str| {
        std::fs::write(
            &m,
            format!(
                "[defaults]\nsize = [64, 64]\nssaa = 1\n\n[[case]]\nname = \"x\"\nmodel = {:?}\ngolden = \"g/x.png\"\n{extra}\n",
                s(&sample())
            ),
        )
        .unwrap()
    };
    let check = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--json", "--out"];
        let out = dir.path().join("out");
        let out = s(&out);
        args.push(&out);
        args.extend_from_slice(extra);
        let (code, stdout, stderr) = rigpose(&args);
        (
            code,
            serde_json::from_str::<serde_json::Value>(&stdout).ok(),
            stderr,
        )
    };
    write("");
    assert_eq!(check(&["--bless"]).0, 0);
    // Damage a 10x6 block of the golden at (20, 30).
    let golden = dir.path().join("g/x.png");
    let mut g = Rgba::read(&golden).unwrap();
    for y in 30..36 {
        for x in 20..30 {
            let i = ((y * 64 + x) * 4) as usize;
            g.pixels[i..i + 4].copy_from_slice(&[0, 0, 255, 255]);
        }
    }
    g.write_png(&golden).unwrap();
    let (code, v, _) = check(&[]);
    assert_eq!(code, 1);
    let damaged = v.unwrap()["cases"][0]["stats"]["diff_pixels"]
        .as_u64()
        .unwrap();
    assert!(damaged > 0);
    write("ignore = [[20, 30, 10, 6]]");
    let (code, v, stderr) = check(&[]);
    let v = v.unwrap_or_else(|| panic!("{stderr}"));
    assert_eq!(code, 0, "{v}");
    assert_eq!(v["cases"][0]["stats"]["ignored_pixels"], 60);
    assert_eq!(v["cases"][0]["stats"]["diff_pixels"], 0);
    // One column short: that column's damaged pixels count again.
    write("ignore = [[20, 30, 9, 6]]");
    let (code, v, _) = check(&[]);
    assert_eq!(code, 1);
    let left = v.unwrap()["cases"][0]["stats"]["diff_pixels"]
        .as_u64()
        .unwrap();
    assert!((1..=6).contains(&left), "{left}");
    // The same region as a mask image (alpha 0 = ignored).
    let mut mask = Rgba::solid(64, 64, [0, 0, 0, 255]);
    for y in 30..36 {
        for x in 20..30 {
            mask.pixels[((y * 64 + x) * 4 + 3) as usize] = 0;
        }
    }
    std::fs::create_dir_all(dir.path().join("masks")).unwrap();
    mask.write_png(&dir.path().join("masks/x.png")).unwrap();
    write("mask = \"masks/x.png\"");
    assert_eq!(check(&[]).0, 0);
    Rgba::solid(32, 64, [0; 4])
        .write_png(&dir.path().join("masks/small.png"))
        .unwrap();
    // Refused, with the line and column of the key (line 9 is the first after `golden`).
    for (extra, needle) in [
        (
            "ignore = [[60, 0, 5, 5]]",
            "m.toml:9:1: case \"x\": ignore[0]: [60, 0, 5, 5] must have a positive width and height and lie inside the 64x64 image",
        ),
        (
            "ignore = [[0, 0, 5]]",
            "m.toml:9:1: case \"x\": ignore[0] must be [x, y, width, height]",
        ),
        (
            "ignore = [[0, -1, 5, 5]]",
            "ignore[0] must be [x, y, width, height]: four whole numbers >= 0",
        ),
        (
            "mask = \"../x.png\"",
            "m.toml:9:1: case \"x\": mask ../x.png: must be a relative path inside",
        ),
        (
            "mask = \"masks/small.png\"",
            "the mask is 32x64, the images are 64x64",
        ),
        ("mask = \"masks/none.png\"", "masks/none.png: cannot read"),
        (
            "max_channel_delta = 256",
            "m.toml:9:1: case \"x\": max_channel_delta 256 must be a whole number from 0 to 255",
        ),
        (
            "size = [1, 2, 3]",
            "m.toml:9:1: case \"x\": size must be [width, height]",
        ),
    ] {
        write(extra);
        let (code, _, stderr) = check(&[]);
        assert_eq!(code, 2, "{extra}: {stderr}");
        assert!(
            stderr.contains("m.toml:") && stderr.contains(needle),
            "{needle:?} not in {stderr}"
        );
    }
}

/// `[[ATTACHMENT|path]]` lines of a JUnit report, in order.
fn attachments(xml: &str) -> Vec<String> {
    xml.lines()
        .filter_map(|l| l.strip_prefix("[[ATTACHMENT|")?.strip_suffix("]]"))
        .map(String::from)
        .collect()
}

#[test]
fn junit_attachments_and_json_name_the_evidence_files_that_exist() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest(dir.path(), &[("front", "front"), ("side", "left")]);
    let out = dir.path().join("out");
    let reports = dir.path().join("reports");
    std::fs::create_dir_all(&reports).unwrap();
    let junit = reports.join("junit.xml");
    let run = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        rigpose(&args)
    };
    assert_eq!(run(&["--bless"]).0, 0);
    let golden = dir.path().join("golden/front.png");
    let mut g = Rgba::read(&golden).unwrap();
    g.pixels[..400].fill(0);
    g.write_png(&golden).unwrap();
    // Absolute by default.
    let (code, stdout, _) = run(&["--junit", junit.to_str().unwrap(), "--json"]);
    assert_eq!(code, 1);
    let xml = std::fs::read_to_string(&junit).unwrap();
    let files = attachments(&xml);
    assert_eq!(files.len(), 2, "{xml}");
    assert!(files[0].ends_with("front.actual.png") && files[1].ends_with("front.diff.png"));
    for f in &files {
        assert!(Path::new(f).is_absolute() && Path::new(f).exists(), "{f}");
    }
    assert_eq!(
        xml.matches("<system-out>").count(),
        1,
        "only the failing case: {xml}"
    );
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let front = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "front")
        .unwrap();
    assert_eq!(front["attachments"], serde_json::json!(files));
    // Relative to a folder: the report's own folder here, so they resolve from the JUnit file.
    let (code, stdout, _) = run(&[
        "--junit",
        junit.to_str().unwrap(),
        "--json",
        "--attachments-relative-to",
        reports.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    let files = attachments(&std::fs::read_to_string(&junit).unwrap());
    assert_eq!(files[0], "../out/front.actual.png");
    for f in &files {
        assert!(reports.join(f).exists(), "{f}");
    }
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let front = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "front")
        .unwrap();
    assert_eq!(front["attachments"], serde_json::json!(files));
    // --case runs exactly the named case.
    let (code, stdout, _) = run(&["--case", "side", "--json"]);
    assert_eq!(code, 0, "{stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["cases"].as_array().unwrap().len(), 1);
    let (code, _, stderr) = run(&["--case", "sid"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--case sid: ") && stderr.contains("has no case of that name"),
        "{stderr}"
    );
}

#[test]
fn check_unused_finds_a_planted_golden_and_nothing_a_case_uses() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(sample(), dir.path().join("walk.glb")).unwrap();
    std::fs::create_dir_all(dir.path().join("poses")).unwrap();
    std::fs::write(dir.path().join("poses/p.json"), "{\"version\": 1}").unwrap();
    let m = dir.path().join("check.toml");
    std::fs::write(
        &m,
        "[defaults]\nsize = [32, 32]\nssaa = 1\n\n\
         [[case]]\nname = \"rest\"\nmodel = \"walk.glb\"\npose = \"poses/p.json\"\ngolden = \"golden/rest.png\"\n\n\
         [[case]]\nname = \"walk\"\nmodel = \"walk.glb\"\nanimation = \"Walk\"\nevery = 0.5\ngolden = \"golden/clips/walk.png\"\n",
    )
    .unwrap();
    let out = dir.path().join("golden/out");
    let run = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        rigpose(&args)
    };
    assert_eq!(run(&["--bless"]).0, 0);
    // Evidence in --out (inside the golden folder here) is never listed.
    std::fs::create_dir_all(&out).unwrap();
    Rgba::solid(2, 2, [0; 4])
        .write_png(&out.join("x.actual.png"))
        .unwrap();
    let (code, stdout, _) = run(&["--unused"]);
    assert_eq!((code, stdout.trim()), (0, "0 unused golden(s)"), "{stdout}");
    // Planted: an old golden, a frame the clip no longer has, a stale joint golden.
    for planted in [
        "golden/old.png",
        "golden/clips/walk@1.500.png",
        "golden/clips/deep/x.joints.json",
    ] {
        let p = dir.path().join(planted);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, b"x").unwrap();
    }
    std::fs::write(dir.path().join("golden/notes.txt"), b"not a golden").unwrap();
    let (code, stdout, _) = run(&["--unused", "--json"]);
    assert_eq!(code, 1, "{stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let listed: Vec<String> = v["unused"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            Path::new(p.as_str().unwrap())
                .strip_prefix(dir.path())
                .unwrap()
                .display()
                .to_string()
        })
        .collect();
    assert_eq!(
        listed,
        [
            "golden/clips/deep/x.joints.json",
            "golden/clips/walk@1.500.png",
            "golden/old.png"
        ]
    );
    let (code, stdout, _) = run(&["--unused"]);
    assert_eq!(code, 1);
    assert!(
        stdout.contains("unused ") && stdout.ends_with("3 unused golden(s)\n"),
        "{stdout}"
    );
}

#[test]
fn the_html_report_lists_failures_first_with_their_images_figures_and_bless_command() {
    use base64::Engine as _;
    let dir = tempfile::tempdir().unwrap();
    let m = manifest(dir.path(), &[("a-pass", "front"), ("b-fail", "left")]);
    let out = dir.path().join("out");
    let report = dir.path().join("report.html");
    let run = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        rigpose(&args)
    };
    assert_eq!(run(&["--bless"]).0, 0);
    // b-fail's golden becomes a-pass's: every image of b-fail differs.
    std::fs::copy(
        dir.path().join("golden/a-pass.png"),
        dir.path().join("golden/b-fail.png"),
    )
    .unwrap();
    let (code, _, stderr) = run(&["--report", report.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // Nothing is fetched: no http(s) URL, no external script or style.
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "the page fetches nothing"
    );
    let fail = html.find("id=\"case-b-fail\"").expect("the failing case");
    let pass = html.find("id=\"case-a-pass\"").expect("the passing case");
    assert!(fail < pass, "failures first");
    let section = &html[fail..pass];
    for needle in [
        "pixels differing",
        "percent",
        "max delta",
        "anti-aliased pixels",
        "tolerance</th><td>at most 0 pixels beyond threshold 0.1",
        "type=\"range\"",
        "flip expected / actual",
        &format!("rigpose check {} --bless --case b-fail", m.display()),
    ] {
        assert!(
            section.contains(needle),
            "{needle:?} not in the failing case"
        );
    }
    // Its expected, actual and diff images are inlined PNGs of the case's size: the golden,
    // the render and the diff image written under --out, byte for byte.
    let uris: Vec<&str> = section
        .split("src=\"data:image/png;base64,")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert_eq!(uris.len(), 3, "three figures, each inlined once");
    // The slider's two images take the figures' sources in the page's script.
    assert_eq!(section.matches("data-copy=\"expected\"").count(), 1);
    assert_eq!(section.matches("data-copy=\"actual\"").count(), 1);
    let bytes: Vec<Vec<u8>> = uris
        .iter()
        .map(|u| base64::engine::general_purpose::STANDARD.decode(u).unwrap())
        .collect();
    assert_eq!(
        bytes[0],
        std::fs::read(dir.path().join("golden/b-fail.png")).unwrap()
    );
    assert_eq!(
        bytes[1],
        std::fs::read(out.join("b-fail.actual.png")).unwrap()
    );
    assert_eq!(
        bytes[2],
        std::fs::read(out.join("b-fail.diff.png")).unwrap()
    );
    for b in &bytes {
        let img = image::load_from_memory(b).unwrap();
        assert_eq!((img.width(), img.height()), (64, 64));
    }
    // The passing case shows its golden.
    assert_eq!(
        html[pass..].matches("src=\"data:image/png;base64,").count(),
        1
    );
}

/// The pixels of a PNG.
fn pixels(path: &Path) -> Rgba {
    Rgba::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn samples(rel: &str) -> String {
    s(&Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("samples")
        .join(rel))
}

#[test]
fn the_view_keys_draw_what_the_render_flags_draw() {
    let dir = tempfile::tempdir().unwrap();
    let reach = samples("poses/reach.json");
    // (case, its keys, the same view as `rigpose render` flags)
    let cases: [(&str, String, Vec<&str>); 8] = [
        ("plain", String::new(), vec![]),
        ("yaw", "yaw = 70".into(), vec!["--yaw", "70"]),
        ("pitch", "pitch = -20".into(), vec!["--pitch", "-20"]),
        (
            "background",
            "background = \"#203040\"".into(),
            vec!["--background", "#203040"],
        ),
        ("grid", "grid = true".into(), vec!["--grid"]),
        ("skeleton", "skeleton = true".into(), vec!["--skeleton"]),
        ("reach", format!("pose = {reach:?}"), vec!["--pose", &reach]),
        (
            "targets",
            format!("pose = {reach:?}\ntargets = true"),
            vec!["--pose", &reach, "--targets"],
        ),
    ];
    let mut text = String::from("[defaults]\nsize = [48, 40]\nssaa = 1\n");
    for (name, keys, _) in &cases {
        text += &format!(
            "\n[[case]]\nname = \"{name}\"\nmodel = {:?}\ngolden = \"g/{name}.png\"\n{keys}\n",
            s(&sample())
        );
    }
    let m = dir.path().join("check.toml");
    std::fs::write(&m, text).unwrap();
    let out = dir.path().join("out");
    // No goldens: every case fails and leaves its render.
    let (code, stdout, stderr) = rigpose(&["check", &s(&m), "--out", &s(&out)]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    let plain = pixels(&out.join("plain.actual.png"));
    let model = s(&sample());
    for (name, _, flags) in &cases {
        let actual = pixels(&out.join(format!("{name}.actual.png")));
        let rendered = dir.path().join(format!("{name}.png"));
        let mut args = vec!["render", &model, "--size", "48x40"];
        args.extend(["--ssaa", "1", "-q", "-o", rendered.to_str().unwrap()]);
        args.extend(flags);
        let (code, _, stderr) = rigpose(&args);
        assert_eq!(code, 0, "{args:?}: {stderr}");
        assert!(
            actual == pixels(&rendered),
            "case {name} draws otherwise than render {flags:?}"
        );
        let base = if *name == "targets" {
            pixels(&out.join("reach.actual.png"))
        } else {
            plain.clone()
        };
        if *name != "plain" {
            assert!(actual != base, "case {name}: the key changed nothing");
        }
    }
}

#[test]
fn an_unknown_key_is_named_at_its_line_and_column_with_the_closest_keys() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("check.toml");
    let case = format!(
        "[[case]]\nname = \"wave\"\nmodel = {:?}\ngolden = \"g/wave.png\"\n",
        s(&sample())
    );
    for (text, want) in [
        (
            format!("{case}yew = 30\n"),
            "5:1: unknown key \"yew\" in case \"wave\"; did you mean \"yaw\"?",
        ),
        (
            format!("[defaults]\nsize = [8, 8]\n  backgruond = \"000000\"\n\n{case}"),
            "3:3: unknown key \"backgruond\" in [defaults]; did you mean \"background\"?",
        ),
        (
            format!("{case}animation = \"Walk\"\nframes = [0.0]\ntargets = true\n"),
            "7:1: case \"wave\": targets marks the IK goals of one pose; it does not go with frames or every",
        ),
        (
            format!("{case}kind = \"joints\"\ngrid = true\n"),
            "6:1: case \"wave\": grid goes with image cases, not joints ones",
        ),
        (
            format!("{case}background = \"grey\"\n"),
            "5:1: case \"wave\": background \"grey\" must be RRGGBB, RRGGBBAA or transparent",
        ),
        (
            format!("{case}yaw = nan\n"),
            "5:1: case \"wave\": yaw NaN must be a finite number of degrees",
        ),
    ] {
        std::fs::write(&m, &text).unwrap();
        let (code, stdout, stderr) = rigpose(&["check", &s(&m)]);
        assert_eq!((code, stdout.as_str()), (2, ""), "{text}");
        assert_eq!(
            stderr,
            format!("rigpose: error: {}:{want}\n", s(&m)),
            "{text}"
        );
    }
}

#[test]
fn quiet_prints_only_failures_and_the_summary_and_a_pass_removes_its_stale_evidence() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = s(&out);
    let m = manifest(dir.path(), &[("a", "front"), ("b", "left")]);
    let run = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--out", &o];
        args.extend(extra);
        rigpose(&args)
    };
    let (code, stdout, _) = run(&["--bless"]);
    assert_eq!(code, 0, "{stdout}");
    assert_eq!(stdout.matches("blessed ").count(), 2, "{stdout}");
    // b now differs from its golden: quiet prints its FAIL line and the summary, nothing else.
    let m2 = manifest(dir.path(), &[("a", "front"), ("b", "right")]);
    assert_eq!(m2, m);
    let (code, stdout, stderr) = run(&["-q"]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    assert!(lines[0].starts_with("FAIL b: "), "{stdout}");
    assert!(
        lines[1].contains("2 case(s) in ")
            && lines[1].ends_with(": 1 passed, 1 failed, 0 error(s)"),
        "{stdout}"
    );
    assert_eq!(stderr, "");
    let (actual, diff) = (out.join("b.actual.png"), out.join("b.diff.png"));
    assert!(actual.exists() && diff.exists());
    // Files beside them that are no case's evidence, or another case's, are left alone.
    let others = [
        out.join("b.notes.txt"),
        out.join("c.actual.png"),
        out.join("b.actual.png.bak"),
    ];
    for f in &others {
        std::fs::write(f, "kept").unwrap();
    }
    // --bless -q: no `blessed` line.
    let (code, stdout, _) = run(&["--bless", "-q"]);
    assert_eq!(code, 0, "{stdout}");
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(stdout.ends_with(", 1 blessed\n"), "{stdout}");
    // b passes now (blessed, then passing): its render and diff image of the failing run are
    // gone, and nothing else.
    assert!(!actual.exists() && !diff.exists());
    for f in &others {
        assert_eq!(std::fs::read_to_string(f).unwrap(), "kept");
    }
    let (code, stdout, _) = run(&[]);
    assert_eq!(code, 0, "{stdout}");
    // Failing again leaves the evidence; passing (b back at its golden's view... the same
    // golden) removes it again.
    manifest(dir.path(), &[("a", "front"), ("b", "left")]);
    assert_eq!(run(&[]).0, 1);
    assert!(actual.exists() && diff.exists());
    manifest(dir.path(), &[("a", "front"), ("b", "right")]);
    assert_eq!(run(&["-q"]).0, 0);
    assert!(!actual.exists() && !diff.exists());
}

#[test]
fn a_humanoid_key_names_the_bones_of_a_cases_pose() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::guessed_forearm_rig(dir.path());
    std::fs::create_dir(dir.path().join("maps")).unwrap();
    std::fs::write(
        dir.path().join("maps/guess.toml"),
        "leftLowerArm = \"Bone.007\"\n",
    )
    .unwrap();
    let bend = dir.path().join("bend.json");
    std::fs::write(
        &bend,
        r#"{"version": 1, "joints": {"@leftLowerArm": {"rotate": {"euler_deg": [0, 0, 60]}}}}"#,
    )
    .unwrap();
    let hand = dir.path().join("hand.json");
    std::fs::write(
        &hand,
        r#"{"version": 1, "joints": {"@leftHand": {"rotate": {"euler_deg": [0, 0, 60]}}}}"#,
    )
    .unwrap();
    let case = |name: &str, pose: &Path, extra: &str| {
        format!(
            "\n[[case]]\nname = \"{name}\"\nmodel = \"guess.glb\"\npose = {:?}\ngolden = \"g/{name}.png\"\n{extra}\n",
            s(pose)
        )
    };
    let m = dir.path().join("check.toml");
    let out = dir.path().join("out");
    let check = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend(extra);
        rigpose(&args)
    };
    let head = "[defaults]\nsize = [48, 48]\nssaa = 1\n";
    let text = [
        head.to_string(),
        case("bare", &bend, ""),
        case("mapped", &bend, "humanoid = \"maps/guess.toml\""),
        case("hand", &hand, ""),
    ]
    .concat();
    std::fs::write(&m, text).unwrap();
    let (code, stdout, stderr) = check(&[]);
    // Without the map the guessed bone is refused; with it the pose applies.
    assert_eq!(code, 2, "{stdout}{stderr}");
    assert!(
        stdout.contains("ERROR bare: ") && stdout.contains("leftLowerArm only guessed"),
        "{stdout}"
    );
    assert!(stdout.contains("FAIL mapped: no golden"), "{stdout}");
    // A pose that uses the map, not the guessed bone, warns about the gap as render does.
    let warning = format!(
        "rigpose: warning: {}: humanoid map: leftLowerArm only guessed; name it with humanoid = MAP.toml\n",
        s(&model)
    );
    assert_eq!(stderr, warning);
    assert_eq!(check(&["-q"]).2, "", "quiet prints no warnings");
    // The case's image is render's with --humanoid.
    let rendered = dir.path().join("r.png");
    let map = dir.path().join("maps/guess.toml");
    let (code, _, stderr) = rigpose(&[
        "render",
        &s(&model),
        "--pose",
        &s(&bend),
        "--humanoid",
        &s(&map),
        "--size",
        "48x48",
        "--ssaa",
        "1",
        "-q",
        "-o",
        &s(&rendered),
    ]);
    assert_eq!((code, stderr.as_str()), (0, ""));
    assert!(pixels(&out.join("mapped.actual.png")) == pixels(&rendered));
    // In [defaults] the map serves every case: nothing is refused and the gap is settled.
    let text = [
        format!("{head}humanoid = \"maps/guess.toml\"\n"),
        case("bare", &bend, ""),
        case("hand", &hand, ""),
    ]
    .concat();
    std::fs::write(&m, text).unwrap();
    let (code, stdout, stderr) = check(&[]);
    assert_eq!((code, stderr.as_str()), (1, ""), "{stdout}");
    assert!(pixels(&out.join("bare.actual.png")) == pixels(&rendered));
    // A map file that does not fit is refused where the key is, or names the model.
    for (map_text, key, want) in [
        (
            "leftLowrArm = \"x\"\n",
            "humanoid = \"maps/bad.toml\"",
            "10:1: case \"bare\": humanoid: ",
        ),
        (
            "",
            "humanoid = \"maps/none.toml\"",
            "10:1: case \"bare\": humanoid ",
        ),
    ] {
        if !map_text.is_empty() {
            std::fs::write(dir.path().join("maps/bad.toml"), map_text).unwrap();
        }
        std::fs::write(&m, [head.to_string(), case("bare", &bend, key)].concat()).unwrap();
        let (code, _, stderr) = check(&[]);
        assert_eq!(code, 2, "{stderr}");
        assert!(
            stderr.starts_with(&format!("rigpose: error: {}:{want}", s(&m))),
            "{stderr}"
        );
    }
    std::fs::write(
        dir.path().join("maps/bad.toml"),
        "leftLowerArm = \"forearm.L\"\n",
    )
    .unwrap();
    let key = "humanoid = \"maps/bad.toml\"";
    std::fs::write(&m, [head.to_string(), case("bare", &bend, key)].concat()).unwrap();
    let (code, stdout, _) = check(&[]);
    assert_eq!(code, 2);
    assert!(
        stdout.contains("ERROR bare: ") && stdout.contains("unknown joint \"forearm.L\" in skin 0"),
        "{stdout}"
    );
}
