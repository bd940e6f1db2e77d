//! Frames of a clip: `rigpose render --frames/--times` as PNGs, a contact sheet, GIF and APNG,
//! the same bytes whatever the thread count.

use std::path::{Path, PathBuf};
use std::process::Command;

use rigpose::Rgba;

fn rigpose_with(threads: Option<&str>, args: &[&str]) -> (i32, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rigpose"));
    cmd.args(args);
    if let Some(n) = threads {
        cmd.env("RAYON_NUM_THREADS", n);
    }
    let out = cmd.output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn sample() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("samples/humanoid.glb")
        .display()
        .to_string()
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// Renders 4 frames of the sample's Walk at 48² in every form into `dir`.
fn render_all(dir: &Path, threads: &str) -> Vec<PathBuf> {
    let base = [
        "render",
        &sample(),
        "--animation",
        "Walk",
        "--size",
        "48x48",
        "--ssaa",
        "1",
        "-q",
    ]
    .map(String::from);
    let run = |extra: &[String]| {
        let mut args: Vec<&str> = base.iter().map(String::as_str).collect();
        args.extend(extra.iter().map(String::as_str));
        let (code, stderr) = rigpose_with(Some(threads), &args);
        assert_eq!(code, 0, "{args:?}: {stderr}");
    };
    let out = |name: &str| s(&dir.join(name));
    run(&["--frames".into(), "4".into(), "-o".into(), out("w.png")]);
    run(&[
        "--frames".into(),
        "4".into(),
        "--sheet".into(),
        "-o".into(),
        out("sheet.png"),
    ]);
    run(&[
        "--times".into(),
        "0,0.25,0.5,0.75".into(),
        "--gif".into(),
        "-o".into(),
        out("w.gif"),
    ]);
    run(&[
        "--frames".into(),
        "4".into(),
        "--apng".into(),
        "-o".into(),
        out("w.apng"),
    ]);
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
}

#[test]
fn frames_sheets_and_animations_are_the_same_bytes_on_one_thread_or_two() {
    let (one, two) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let a = render_all(one.path(), "1");
    let b = render_all(two.path(), "2");
    let names = |v: &[PathBuf]| {
        v.iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect::<Vec<_>>()
    };
    assert_eq!(
        names(&a),
        [
            "sheet.png",
            "w-000.png",
            "w-001.png",
            "w-002.png",
            "w-003.png",
            "w.apng",
            "w.gif"
        ]
    );
    assert_eq!(names(&a), names(&b));
    for (x, y) in a.iter().zip(&b) {
        assert!(
            std::fs::read(x).unwrap() == std::fs::read(y).unwrap(),
            "{} differs between 1 and 2 threads",
            x.display()
        );
    }
    // The clip moves: its frames differ; frame k sits in cell k of the 2x2 sheet, pixel for
    // pixel (one camera frames the whole clip, the same for the sheet and the frames).
    let frames: Vec<Rgba> = (0..4)
        .map(|k| Rgba::read(&one.path().join(format!("w-00{k}.png"))).unwrap())
        .collect();
    assert_ne!(frames[0], frames[1]);
    let sheet = Rgba::read(&one.path().join("sheet.png")).unwrap();
    assert_eq!((sheet.width, sheet.height), (96, 96));
    for (k, f) in frames.iter().enumerate() {
        let (cx, cy) = ((k % 2) as u32 * 48, (k / 2) as u32 * 48);
        for y in 0..48 {
            let row = |img: &Rgba, x0: u32, y0: u32| {
                let i = (((y0 + y) * img.width + x0) * 4) as usize;
                img.pixels[i..i + 48 * 4].to_vec()
            };
            assert_eq!(row(&sheet, cx, cy), row(f, 0, 0), "frame {k}, row {y}");
        }
    }
    // The APNG holds the same four frames, losslessly, 0.25 s each (a 1 s clip in 4 frames
    // spans 0, 1/3, 2/3, 1: 333 ms apart).
    let bytes = std::fs::read(one.path().join("w.apng")).unwrap();
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    assert_eq!(reader.info().animation_control.unwrap().num_frames, 4);
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    for f in &frames {
        reader.next_frame(&mut buf).unwrap();
        assert_eq!(reader.info().frame_control.unwrap().delay_num, 333);
        assert_eq!(&buf, &f.pixels);
    }
    let gif = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(
        std::fs::read(one.path().join("w.gif")).unwrap(),
    ))
    .unwrap();
    let decoded = image::AnimationDecoder::into_frames(gif)
        .collect_frames()
        .unwrap();
    assert_eq!(decoded.len(), 4);
    assert_eq!(decoded[0].delay().numer_denom_ms(), (250, 1));
}

#[test]
fn frame_options_are_checked_and_a_failed_run_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = s(&dir.path().join("w.png"));
    for (args, needle) in [
        (
            vec!["--animation", "Walk"],
            "--animation needs --time T (one pose), or --frames N or --times",
        ),
        (
            vec!["--animation", "Nope", "--frames", "3"],
            "unknown animation \"Nope\" (the model has: 0 \"Wave\", 1 \"Walk\")",
        ),
        (
            vec!["--animation", "Walk", "--frames", "0"],
            "--frames: 0 frames: must be 1 to 1000",
        ),
        (
            vec!["--animation", "Walk", "--times", "0,-1"],
            "--times: time -1 must be a finite number of seconds >= 0",
        ),
        (
            vec!["--animation", "Walk", "--frames", "3", "--time", "1"],
            "cannot be used with",
        ),
        (vec!["--frames", "3"], "--animation"),
        (vec!["--sheet"], "--frames"),
        (
            vec!["--animation", "Walk", "--frames", "3", "--gif"],
            "the output must be a .gif file with --gif",
        ),
        (
            vec![
                "--animation",
                "Walk",
                "--frames",
                "3",
                "--rotate",
                "nope=0,0,1",
            ],
            "unknown joint \"nope\"",
        ),
    ] {
        let model = sample();
        let mut all = vec!["render", model.as_str()];
        all.extend(args.iter());
        all.extend(["-o", &out, "--size", "16x16"]);
        let (code, stderr) = rigpose_with(None, &all);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{needle:?} not in {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
    }
    // Into a folder that does not exist: nothing is left anywhere.
    let missing = s(&dir.path().join("no/w.png"));
    let (code, _) = rigpose_with(
        None,
        &[
            "render",
            &sample(),
            "--animation",
            "Walk",
            "--frames",
            "3",
            "-o",
            &missing,
            "--size",
            "16x16",
        ],
    );
    assert_eq!(code, 2);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
