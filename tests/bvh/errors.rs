//! Malformed files: each error names the file, the line and column, and what is wrong.

use std::path::Path;
use std::time::Instant;

use rigpose::bvh::{self, Problem, MAX_JOINTS};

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
            17,
            "Frames: 3",
            "line 21, column 1: the file ends after 2 of the 3 frames that `Frames:` declares",
        ),
        (
            17,
            "Frames: 1",
            "line 20, column 1: more frame lines than the 1 that `Frames:` declares",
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

#[test]
fn a_huge_frame_count_fails_fast_at_the_end_of_the_data() {
    let start = Instant::now();
    for frames in ["4000000000", "18446744073709551615"] {
        let text = with_line(17, &format!("Frames: {frames}"));
        let e = error_of(&text);
        assert!(
            e.ends_with(&format!(
                "the file ends after 2 of the {frames} frames that `Frames:` declares"
            )),
            "{e}"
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
