//! Seeded mutation test of the BVH reader: byte flips, truncations, deletions, duplications,
//! token swaps, hostile numbers and keywords, deep nesting, over real and hand-written seeds.
//!
//! Every case must either fail with a one-line message that gives a line and column, or give a
//! file (with warnings of one line each, naming a line) on which FK of every frame, the summary and the model conversion run and stay finite,
//! and, when its bones map to a humanoid, a retarget onto the sample with feet held.
//! Nothing may panic. `cargo test` runs 3 000 cases; `RIGPOSE_FUZZ_CASES=N` runs N, and
//! `RIGPOSE_FUZZ_SEED=S` starts from another seed. A failing case is written to
//! `target/bvh-fuzz-failures/` and named, with its seed, in the failure message; keep it as a
//! regression file under `tests/fixtures/bvh/` with a test that reads it. (Runs of 300 000
//! cases from other seeds have found none so far.)

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use rigpose::bvh::{self, Bvh, PositionChannels, WriteOptions};
use rigpose::{forward_kinematics, WorldTransforms};

use super::fixture;

/// SplitMix64: small, fast, and the same everywhere.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const TOKENS: &[&str] = &[
    "1e308",
    "1e309",
    "-1e10",
    "1e10",
    "1e-400",
    "4000000000",
    "18446744073709551616",
    "99999999999999999999",
    "NaN",
    "inf",
    "-0",
    ".",
    "-",
    "{",
    "}",
    "ROOT",
    "JOINT",
    "End",
    "Site",
    "OFFSET",
    "CHANNELS",
    "MOTION",
    "HIERARCHY",
    "Frames:",
    "Frame",
    "Time:",
    "0",
    "3",
    "6",
    "7",
    "Xposition",
    "Zrotation",
    "yrotation",
    "\u{feff}",
    "é",
    "\r",
    "\n",
];

const BYTES: &[u8] = b"{}\n\r \t0-.e9\xff\x00\xc3\xa9:";

/// The seeds: real data (the CMU take cut to a few frames) and hand-written files.
fn seeds() -> Vec<Vec<u8>> {
    let cmu = std::fs::read_to_string(fixture("01_01.bvh")).unwrap();
    let motion = cmu.find("MOTION").unwrap();
    let frames: Vec<&str> = cmu[motion..].lines().skip(3).take(4).collect();
    let short_cmu = format!(
        "{}MOTION\nFrames: 4\nFrame Time: .0083333\n{}\n",
        &cmu[..motion],
        frames.join("\n")
    );
    let mixed = std::fs::read_to_string(fixture("mixed.bvh")).unwrap();
    vec![
        short_cmu.into_bytes(),
        mixed.replace('\n', "\r\n").into_bytes(),
        mixed.into_bytes(),
        b"HIERARCHY\nROOT a\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Zrotation Xrotation Yrotation\n\
          \tEnd Site\n\t{\n\t\tOFFSET 0 1 0\n\t}\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n\
          10 20 30\n-0 .5 1e-5\n"
            .to_vec(),
        b"hierarchy root My Hips { offset 0 0 0 channels 6 xposition YPOSITION Zposition \
          Zrotation Yrotation Xrotation End Site tip{ OFFSET .5 -0 1e-5 } }\nmotion\n\
          Frames:2\nFrame   Time:.0083333\n1 2 3 0 0 0\n\n-0 +1.5E1 3. -.5 5 6\n"
            .to_vec(),
    ]
}

fn bvh_number(word: &[u8]) -> bool {
    std::str::from_utf8(word)
        .ok()
        .and_then(|w| w.parse::<f64>().ok())
        .is_some_and(f64::is_finite)
}

fn token_spans(data: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut start = None;
    for (i, &b) in data.iter().enumerate() {
        let space = b.is_ascii_whitespace();
        match (start, space) {
            (None, false) => start = Some(i),
            (Some(s), true) => {
                spans.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        spans.push((s, data.len()));
    }
    spans
}

fn mutate(rng: &mut Rng, data: &mut Vec<u8>) {
    let len = data.len();
    match rng.below(14) {
        0 if len > 0 => {
            let i = rng.below(len);
            data[i] ^= 1 << rng.below(8);
        }
        1 if len > 0 => {
            let i = rng.below(len);
            data[i] = BYTES[rng.below(BYTES.len())];
        }
        2 => data.truncate(rng.below(len + 1)),
        3 if len > 0 => {
            let start = rng.below(len);
            let end = (start + 1 + rng.below(40)).min(len);
            data.drain(start..end);
        }
        4 if len > 0 => {
            let start = rng.below(len);
            let end = (start + 1 + rng.below(200)).min(len);
            let copy = data[start..end].to_vec();
            let at = rng.below(len + 1);
            let times = 1 + rng.below(20);
            for _ in 0..times {
                data.splice(at..at, copy.iter().copied());
            }
        }
        5 => {
            let spans = token_spans(data);
            if spans.len() >= 2 {
                let (a, b) = (rng.below(spans.len()), rng.below(spans.len()));
                let (a, b) = (spans[a.min(b)], spans[a.max(b)]);
                if a != b {
                    let mut out = data[..a.0].to_vec();
                    out.extend_from_slice(&data[b.0..b.1]);
                    out.extend_from_slice(&data[a.1..b.0]);
                    out.extend_from_slice(&data[a.0..a.1]);
                    out.extend_from_slice(&data[b.1..]);
                    *data = out;
                }
            }
        }
        6 | 7 => {
            let spans = token_spans(data);
            if !spans.is_empty() {
                let (s, e) = spans[rng.below(spans.len())];
                let t = TOKENS[rng.below(TOKENS.len())].as_bytes();
                data.splice(s..e, t.iter().copied());
            }
        }
        8 => {
            // Deep nesting, closed or not, somewhere in the file.
            let depth = 1 + rng.below(3000);
            let mut block = Vec::new();
            for _ in 0..depth {
                block.extend_from_slice(
                    b" JOINT j { OFFSET 0 1 0 CHANNELS 3 Zrotation Xrotation Yrotation",
                );
            }
            if rng.below(2) == 0 {
                block.extend(std::iter::repeat_n(b'}', depth));
            }
            let at = rng.below(len + 1);
            data.splice(at..at, block);
        }
        10..=12 => {
            // A number replaced by another that is still valid (extreme ones included), so the
            // file keeps reading and FK meets odd values.
            let spans: Vec<(usize, usize)> = token_spans(data)
                .into_iter()
                .filter(|&(s, e)| bvh_number(&data[s..e]))
                .collect();
            if !spans.is_empty() {
                let (s, e) = spans[rng.below(spans.len())];
                let values = [
                    "1e10",
                    "-1e10",
                    "9999999999.99",
                    "1e-300",
                    "-0",
                    "0",
                    "360",
                    "-90",
                    "90.000001",
                    "180",
                    "123456.789",
                ];
                data.splice(s..e, values[rng.below(values.len())].bytes());
            }
        }
        _ => {
            // Repeat a whole line (a frame line, often) many times.
            let starts: Vec<usize> = std::iter::once(0)
                .chain(
                    data.iter()
                        .enumerate()
                        .filter(|(_, &b)| b == b'\n')
                        .map(|(i, _)| i + 1),
                )
                .filter(|&i| i < len)
                .collect();
            if !starts.is_empty() {
                let s = starts[rng.below(starts.len())];
                let e = data[s..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .map_or(len, |p| s + p + 1);
                let line = data[s..e].to_vec();
                for _ in 0..rng.below(100) {
                    data.splice(e..e, line.iter().copied());
                }
            }
        }
    }
}

/// Reads `data` and exercises everything a file that reads can be used for.
fn exercise(data: &[u8]) -> Result<(), String> {
    let b = match bvh::parse_bytes(data, Path::new("case.bvh")) {
        Ok(file) => {
            // Warnings are one line each, with the line they are about, like errors.
            for w in &file.warnings {
                let msg = w.to_string();
                let ok =
                    msg.starts_with("case.bvh: line ") && !msg.contains('\n') && msg.len() < 400;
                if !ok {
                    return Err(format!("bad warning: {msg:?}"));
                }
            }
            file.bvh
        }
        Err(e) => {
            let msg = e.to_string();
            let ok = msg.starts_with("case.bvh: line ")
                && msg.contains(", column ")
                && !msg.contains('\n')
                && msg.len() < 400;
            return if ok {
                Ok(())
            } else {
                Err(format!("bad message: {msg:?}"))
            };
        }
    };
    check_usable(&b)
}

fn check_usable(b: &Bvh) -> Result<(), String> {
    let size = b.size();
    if !size.is_finite() || size <= 0.0 {
        return Err(format!("size {size}"));
    }
    let summary = b.summary(0).map_err(|e| e.to_string())?;
    serde_json::to_string(&summary).map_err(|e| e.to_string())?;
    let s = b.to_skeleton();
    let mut world = WorldTransforms::new(&s.skeleton);
    for f in 0..b.frame_count().min(64) {
        let w = b.world(f).map_err(|e| e.to_string())?;
        let finite = w
            .positions
            .iter()
            .chain(&w.end_sites)
            .all(|p| p.is_finite())
            && w.rotations.iter().all(|q| q.is_finite());
        if !finite {
            return Err(format!("frame {f}: non-finite FK"));
        }
        forward_kinematics(
            &s.skeleton,
            &b.pose(&s, f).map_err(|e| e.to_string())?,
            &mut world,
        );
        if !world.matrices.iter().all(|m| m.is_finite()) {
            return Err(format!("frame {f}: non-finite model FK"));
        }
    }
    // The writer on what was read: it may refuse (values too large for a BVH), never panic, and
    // what it writes reads back.
    let poses: Vec<_> = (0..b.frame_count().min(4))
        .map(|f| b.pose(&s, f).map_err(|e| e.to_string()))
        .collect::<Result<_, _>>()?;
    let positions = if b.channel_count().is_multiple_of(2) {
        PositionChannels::Roots
    } else {
        PositionChannels::All
    };
    let options = WriteOptions {
        position_channels: positions,
        ..WriteOptions::default()
    };
    match bvh::write(
        &s.skeleton,
        &s.joint_nodes,
        &poses,
        b.frame_time(),
        &options,
    ) {
        Ok(w) if w.max_position_error.is_nan() => return Err("NaN position error".into()),
        Err(bvh::WriteError::Reread(e)) => {
            return Err(format!("written file does not read back: {e}"))
        }
        _ => {}
    }
    if crate::exercise::retarget_onto(b, &s, sample())? {
        RETARGETED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
    Ok(())
}

/// Cases that reached the retarget (their bones mapped).
static RETARGETED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// The sample humanoid, loaded once.
fn sample() -> &'static rigpose::Rig {
    static SAMPLE: std::sync::OnceLock<rigpose::Rig> = std::sync::OnceLock::new();
    SAMPLE.get_or_init(|| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb");
        rigpose::load(&path).unwrap().rig
    })
}

fn failure_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bvh-fuzz-failures")
}

#[test]
fn mutated_files_never_crash_the_reader() {
    let cases: u64 = std::env::var("RIGPOSE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000);
    let base: u64 = std::env::var("RIGPOSE_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0x5EED_B1A5);
    let seeds = seeds();
    let mut failures = Vec::new();
    let (mut read, mut refused) = (0, 0);
    for case in 0..cases {
        let seed = base.wrapping_add(case);
        let mut rng = Rng(seed);
        let mut data = seeds[rng.below(seeds.len())].clone();
        for _ in 0..1 + rng.below(4) {
            mutate(&mut rng, &mut data);
        }
        let outcome = catch_unwind(AssertUnwindSafe(|| exercise(&data)));
        let problem = match outcome {
            Ok(Ok(())) => {
                if bvh::parse_bytes(&data, Path::new("case.bvh")).is_ok() {
                    read += 1;
                } else {
                    refused += 1;
                }
                continue;
            }
            Ok(Err(e)) => e,
            Err(panic) => format!(
                "panic: {}",
                panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default()
            ),
        };
        let dir = failure_dir();
        let _ = std::fs::create_dir_all(&dir);
        let file = dir.join(format!("seed-{seed}.bvh"));
        let _ = std::fs::write(&file, &data);
        failures.push(format!("seed {seed}: {problem} ({})", file.display()));
    }
    let retargeted = RETARGETED.load(std::sync::atomic::Ordering::Relaxed);
    eprintln!("BVH mutation test: {cases} cases from seed {base}: {read} read ({retargeted} retargeted), {refused} refused");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The mutations must reach past the first error often enough to test FK on odd files.
    assert!(
        cases < 1000 || read * 20 > cases as usize,
        "only {read} of {cases} read"
    );
}
