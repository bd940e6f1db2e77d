//! Malformed files: each error names the file, the line and column, and what is wrong.

use std::path::Path;
use std::time::Instant;

use rigpose::bvh::{self, Bvh, Problem, MAX_JOINTS};

/// A small valid file; cases below replace one of its lines.
const BASE: &[&str] = &[
    "HIERARCHY",                                                                // 1
    "ROOT Hips",                                                                // 2
    "{",                                                                        // 3
    "\tOFFSET 0 0 0",                                                           // 4
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation", // 5
    "\tJOINT Chest",                                                            // 6
    "\t{",                                                                      // 7
    "\t\tOFFSET 0 5 0",                                                         // 8
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation",                             // 9
    "\t\tEnd Site",                                                             // 10
    "\t\t{",                                                                    // 11
    "\t\t\tOFFSET 0 3 0",                                                       // 12
    "\t\t}",                                                                    // 13
    "\t}",                                                                      // 14
    "}",                                                                        // 15
    "MOTION",                                                                   // 16
    "Frames: 2",                                                                // 17
    "Frame Time: 0.033333",                                                     // 18
    "0 0 0 0 0 0 0 0 0",                                                        // 19
    "1 2 3 4 5 6 7 8 9",                                                        // 20
];

/// BASE with line `line` (1-based) replaced.
fn with_line(line: usize, text: &str) -> String {
    let mut lines: Vec<&str> = BASE.to_vec();
    lines[line - 1] = text;
    lines.join("\n") + "\n"
}

fn error_of(text: &str) -> String {
    match bvh::parse(text, Path::new("test.bvh")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_base_file_is_valid() {
    let b = super::parse(&with_line(1, "HIERARCHY"));
    assert_eq!(b.frame_count(), 2);
}

#[test]
fn each_malformed_line_is_reported_where_it_is() {
    let cases: &[(usize, &str, &str)] = &[
        (3, "", "line 4, column 2: expected `{`, found `OFFSET`"),
        (
            8,
            "\t\tOFFSET 0 5",
            "line 9, column 3: expected a number, found `CHANNELS`",
        ),
        (
            9,
            "\t\tCHANNELS 4 Zrotation Xrotation Yrotation",
            "line 9, column 12: a joint has 0, 3 or 6 channels, found `4`",
        ),
        (
            9,
            "\t\tCHANNELS 3 Zrotation Wrotation Yrotation",
            "line 9, column 24: expected a channel (Xposition, Yposition, Zposition, Xrotation, \
             Yrotation, Zrotation), found `Wrotation`",
        ),
        (
            9,
            "\t\tCHANNELS 3 Zrotation Zrotation Yrotation",
            "line 9, column 24: channel `Zrotation` appears twice in this joint",
        ),
        (
            9,
            "\t\tCHANNELS 3 Xposition Yrotation Zrotation",
            "line 9, column 3: a joint's position channels come as all three axes or none; this \
             joint has 1",
        ),
        (
            20,
            "1 2 3 4 5 6 7 8",
            "line 20, column 16: frame 1 has 8 values, but the hierarchy has 9 channels",
        ),
        (
            19,
            "0 0 0 0 0 0 0 0 0 0",
            "line 19, column 19: frame 0 has more than the hierarchy's 9 channels",
        ),
        (
            19,
            "0 0 abc 0 0 0 0 0 0",
            "line 19, column 5: expected a number, found `abc`",
        ),
        (
            20,
            "1 2 3 4 1e400 6 7 8 9",
            "line 20, column 9: `1e400` is out of range: BVH numbers must lie within ±1e10",
        ),
        (
            20,
            "1 2 nan 4 5 6 7 8 9",
            "line 20, column 5: expected a number, found `nan`",
        ),
        (
            16,
            "}",
            "line 16, column 1: expected `ROOT` or `MOTION`, found `}`",
        ),
        (
            6,
            "\tJOINT",
            "line 6, column 7: expected a joint name after `JOINT`",
        ),
        (
            10,
            "\t\tEnd Sight",
            "line 10, column 7: expected `Site` after `End`, found `Sight`",
        ),
        (
            18,
            "Frame Time: 0",
            "line 18, column 13: the frame time must be a positive number of seconds, found `0`",
        ),
        (
            17,
            "Frames: -1",
            "line 17, column 9: expected the frame count (a whole number), found `-1`",
        ),
        (
            18,
            "Frame Time: 0.03 0.04",
            "line 18, column 18: expected the end of the line after the frame time, found `0.04`",
        ),
        (
            13,
            "",
            "line 16, column 1: expected `JOINT`, `End Site` or `}`, found `MOTION`",
        ),
        (
            17,
            "Frame: 2",
            "line 17, column 1: expected `Frames:`, found `Frame:`",
        ),
        (
            1,
            "HIERARCHY}",
            "line 1, column 10: expected `ROOT`, found `}`",
        ),
    ];
    for (line, text, expected) in cases {
        let got = error_of(&with_line(*line, text));
        assert_eq!(
            got,
            format!("test.bvh: {expected}"),
            "line {line} = {text:?}"
        );
    }
}

#[test]
fn whole_file_problems() {
    assert_eq!(
        error_of("hello"),
        "test.bvh: line 1, column 1: expected `HIERARCHY`, found `hello`"
    );
    assert_eq!(
        error_of(""),
        "test.bvh: line 1, column 1: expected `HIERARCHY`, found the end of the file"
    );
    let truncated = BASE[..15].join("\n") + "\n";
    assert_eq!(
        error_of(&truncated),
        "test.bvh: line 16, column 1: expected `ROOT` or `MOTION`, found the end of the file"
    );
    let no_channels =
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 3\nFrame Time: 1\n";
    assert_eq!(
        error_of(no_channels),
        "test.bvh: line 8, column 9: the hierarchy has no channels, so `Frames:` must be 0, found 3"
    );
    let mut bytes = with_line(2, "ROOT Hips").into_bytes();
    bytes[17] = 0xff; // the `p` of `Hips`
    let e = bvh::parse_bytes(&bytes, Path::new("test.bvh")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "test.bvh: line 2, column 8: the file is not UTF-8 text"
    );
    assert_eq!(e.problem(), Some(&Problem::NotUtf8));
    let e = bvh::read(Path::new("/nonexistent/take.bvh")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/take.bvh: cannot read: "),
        "{e}"
    );
}

/// BASE with `Frames:` replaced and `extra` motion lines appended; the file and its warnings.
fn with_frames(declared: &str, extra: &[&str]) -> (Bvh, Vec<String>) {
    let mut lines: Vec<&str> = BASE.to_vec();
    lines[16] = declared;
    lines.extend_from_slice(extra);
    let text = lines.join("\n") + "\n";
    let file = bvh::parse(&text, Path::new("test.bvh")).unwrap_or_else(|e| panic!("{e}"));
    let warnings = file.warnings.iter().map(|w| w.to_string()).collect();
    (file.bvh, warnings)
}

#[test]
fn a_motion_line_past_the_declared_count_is_read_with_a_warning() {
    // What MotionBuilder exports: one line more than `Frames:` says.
    let (b, warnings) = with_frames("Frames: 2", &["-1 -2 -3 -4 -5 -6 -7 -8 -9"]);
    assert_eq!(
        warnings,
        ["test.bvh: line 17: `Frames:` declares 2 frames but 3 follow (the first past the count \
          on line 21); reading 3"]
    );
    assert_eq!(b.frame_count(), 3);
    let base = super::parse(&with_line(1, "HIERARCHY"));
    for f in 0..2 {
        assert_eq!(b.frame(f).unwrap(), base.frame(f).unwrap(), "frame {f}");
    }
    let last: Vec<f64> = (1..=9).map(|v| -f64::from(v)).collect();
    assert_eq!(b.frame(2).unwrap(), &last[..]);
    // FK of the extra frame: the root's position channels place it.
    let w = b.world(2).unwrap();
    assert_eq!(w.positions[0], glam::DVec3::new(-1.0, -2.0, -3.0));

    // `Frames: 0` followed by lines, and several lines past the count.
    let (b, warnings) = with_frames("Frames: 0", &[]);
    assert_eq!(b.frame_count(), 2);
    assert_eq!(
        warnings,
        ["test.bvh: line 17: `Frames:` declares 0 frames but 2 follow (the first past the count \
          on line 19); reading 2"]
    );
    let (b, warnings) = with_frames("Frames: 1", &["0 0 0 0 0 0 0 0 0", "", "1 1 1 1 1 1 1 1 1"]);
    assert_eq!(b.frame_count(), 4);
    assert_eq!(b.frame(3).unwrap(), &[1.0; 9]);
    assert!(
        warnings[0].ends_with(
            "declares 1 frame but 4 follow (the first past the count on line 20); reading 4"
        ),
        "{warnings:?}"
    );
}

#[test]
fn fewer_motion_lines_than_declared_are_read_with_a_warning() {
    let (b, warnings) = with_frames("Frames: 3", &[]);
    assert_eq!(
        warnings,
        ["test.bvh: line 17: `Frames:` declares 3 frames but 2 follow; reading 2"]
    );
    assert_eq!(b.frame_count(), 2);
    assert_eq!(
        b.frame(1).unwrap(),
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    );
    assert!(b.frame(2).is_err());
    // The count and the lines agreeing gives no warning.
    assert!(with_frames("Frames: 2", &[]).1.is_empty());
    // Every line gone: a take without frames, as `Frames: 0` gives.
    let text = BASE[..18].join("\n") + "\n";
    let file = bvh::parse(&text, Path::new("test.bvh")).unwrap();
    assert_eq!(file.bvh.frame_count(), 0);
    assert_eq!(
        file.warnings[0].to_string(),
        "test.bvh: line 17: `Frames:` declares 2 frames but 0 follow; reading 0"
    );
}

#[test]
fn a_truncated_last_line_is_still_an_error_whatever_the_count() {
    // Blender's importer fails on a line with fewer values than channels too.
    for declared in ["Frames: 2", "Frames: 3", "Frames: 1"] {
        let mut lines: Vec<&str> = BASE.to_vec();
        lines[16] = declared;
        lines[19] = "1 2 3 4 5";
        let text = lines.join("\n");
        assert_eq!(
            error_of(&text),
            "test.bvh: line 20, column 10: frame 1 has 5 values, but the hierarchy has 9 channels",
            "{declared}"
        );
    }
}

#[test]
fn a_huge_frame_count_reads_what_is_there_fast() {
    let start = Instant::now();
    for frames in ["4000000000", "18446744073709551615"] {
        let (b, warnings) = with_frames(&format!("Frames: {frames}"), &[]);
        assert_eq!(b.frame_count(), 2);
        assert_eq!(
            warnings,
            [format!(
                "test.bvh: line 17: `Frames:` declares {frames} frames but 2 follow; reading 2"
            )]
        );
    }
    let e = error_of(&with_line(17, "Frames: 18446744073709551616"));
    assert!(
        e.contains("expected the frame count (a whole number)"),
        "{e}"
    );
    assert!(start.elapsed().as_secs_f64() < 1.0);
}

#[test]
fn hierarchies_past_the_joint_limit_are_refused_and_deep_ones_are_read() {
    // A flat root with MAX_JOINTS children is one node too many.
    let mut text = String::from("HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 0\n");
    for _ in 0..MAX_JOINTS {
        text.push_str("JOINT j{OFFSET 0 0 0 CHANNELS 0}\n");
    }
    text.push_str("}\nMOTION\nFrames: 0\nFrame Time: 1\n");
    let e = bvh::parse(&text, Path::new("test.bvh")).unwrap_err();
    assert_eq!(e.problem(), Some(&Problem::TooManyJoints));
    assert_eq!(e.line_column(), Some((MAX_JOINTS + 5, 1)));

    // A chain 50 000 deep: no recursion, so no stack overflow, in the reader or in FK.
    let depth = 50_000;
    let mut text =
        String::from("HIERARCHY\nROOT r{OFFSET 0 0 0 CHANNELS 3 Zrotation Xrotation Yrotation\n");
    for _ in 1..depth {
        text.push_str("JOINT j{OFFSET 0 1 0 CHANNELS 3 Zrotation Xrotation Yrotation\n");
    }
    text.push_str("End Site{OFFSET 0 1 0}\n");
    text.push_str(&"}".repeat(depth));
    text.push_str("\nMOTION\nFrames: 1\nFrame Time: 1\n");
    text.push_str(&"0 0 0 ".repeat(depth));
    text.push('\n');
    let b = super::parse(&text);
    assert_eq!(b.joints().len(), depth);
    let w = b.world(0).unwrap();
    assert_eq!(w.end_sites[0].y, depth as f64);
    let s = b.to_skeleton();
    assert_eq!(s.skeleton.depth(s.end_site_nodes[0]), depth);
}
