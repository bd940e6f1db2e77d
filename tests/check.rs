//! `rigpose diff` and `rigpose check`: exit codes, counts, the bless → pass → fail cycle,
//! partitions and reports.

use std::path::{Path, PathBuf};
use std::process::Command;

use rigpose::image_io::Rgba;

fn rigpose(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rigpose"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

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
        stderr.contains("bad.toml") && stderr.contains("line "),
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
