//! Reading BVH text into a [`Bvh`].
//!
//! The hierarchy is read word by word (line breaks only end joint names), with an explicit stack
//! of open joints instead of recursion, so a hostile file nested 100 000 deep cannot overflow the
//! call stack. The motion is read line by line: each frame is one line holding exactly the
//! hierarchy's channel count. Keywords, channel names and the `Frames:` / `Frame Time:` labels
//! are matched without regard to ASCII case, as Blender's importer does.
//!
//! Every frame line present is read, whatever `Frames:` declares: Blender's importer (4.2's
//! `io_anim_bvh`) reads every non-empty line after `Frame Time:` and uses the count only for the
//! scene's length, and exporters such as MotionBuilder write one line more than they declare. A
//! count that differs from the lines is a [`BvhWarning`] returned beside the document. A line
//! with fewer values than channels stays an error: Blender fails on it too.
//!
//! Hostile input is bounded: at most [`MAX_JOINTS`] joints, channel counts of 0, 3 or 6, every
//! number finite and within ±[`MAX_ABS_VALUE`], and memory for frames reserved from what the
//! rest of the text can hold, never from the `Frames:` header alone (a header claiming four
//! billion frames followed by three lines reads three frames, with a warning, having reserved
//! what those lines could hold).

use std::path::Path;

use super::channel::{Channel, RotationOrder};
use super::document::{Bvh, EndSite, Joint};
use super::error::{BvhError, BvhWarning, Found, Problem, WarningKind, MAX_ABS_VALUE, MAX_JOINTS};
use super::lex::{Lexer, Pos, Token};

/// A BVH file as read: the document, and the problems that did not stop reading it.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhFile {
    /// The hierarchy and motion.
    pub bvh: Bvh,
    /// Problems that did not stop reading (each one line, file and line included), for the
    /// caller to show; the reader prints nothing.
    pub warnings: Vec<BvhWarning>,
}

/// Reads the BVH file at `path`.
pub fn read(path: &Path) -> Result<BvhFile, BvhError> {
    let bytes = std::fs::read(path).map_err(|source| BvhError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_bytes(&bytes, path)
}

/// Parses BVH bytes (UTF-8, with or without a byte-order mark); `path` names the file in errors.
pub fn parse_bytes(bytes: &[u8], path: &Path) -> Result<BvhFile, BvhError> {
    match std::str::from_utf8(bytes) {
        Ok(text) => parse(text, path),
        Err(e) => {
            // The valid prefix is text; point at the first byte that is not.
            let prefix = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or("");
            let mut lx = Lexer::new(prefix, path);
            while lx.next_word().is_some() {}
            Err(lx.error(lx.here(), Problem::NotUtf8))
        }
    }
}

/// Parses BVH text; `path` names the file in errors.
pub fn parse(text: &str, path: &Path) -> Result<BvhFile, BvhError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lx = Lexer::new(text, path);
    let (joints, end_sites, channel_count) = hierarchy(&mut lx)?;
    let motion = motion(&mut lx, channel_count)?;
    let warnings = motion
        .count_mismatch
        .map(|(line, kind)| BvhWarning {
            file: path.to_path_buf(),
            line,
            kind,
        })
        .into_iter()
        .collect();
    Ok(BvhFile {
        bvh: Bvh {
            joints,
            end_sites,
            channel_count,
            frame_count: motion.frames,
            frame_time: motion.frame_time,
            values: motion.values,
        },
        warnings,
    })
}

/// Reads a number word: finite, within ±[`MAX_ABS_VALUE`]; `-0` becomes `0`.
pub(crate) fn parse_number(text: &str) -> Result<f64, Problem> {
    // `f64::from_str` also takes `inf`, `NaN` and `infinity`; BVH numbers are plain decimals.
    let plain = !text.is_empty()
        && text
            .bytes()
            .all(|b| matches!(b, b'0'..=b'9' | b'+' | b'-' | b'.' | b'e' | b'E'));
    let value: f64 = match plain.then(|| text.parse().ok()).flatten() {
        Some(v) => v,
        None => {
            return Err(Problem::NotANumber {
                found: Found::token(text),
            })
        }
    };
    if value.abs() > MAX_ABS_VALUE || !value.is_finite() {
        return Err(Problem::OutOfRange {
            found: super::error::quote(text),
        });
    }
    Ok(if value == 0.0 { 0.0 } else { value })
}

fn number(lx: &mut Lexer<'_>) -> Result<f64, BvhError> {
    let t = lx.expect_word("a number")?;
    parse_number(t.text).map_err(|p| lx.error(t.pos, p))
}

fn expected(lx: &Lexer<'_>, t: Option<Token<'_>>, expected: &'static str) -> BvhError {
    match t {
        Some(t) => lx.error(
            t.pos,
            Problem::Expected {
                expected,
                found: Found::token(t.text),
            },
        ),
        None => lx.error(
            lx.here(),
            Problem::Expected {
                expected,
                found: Found::EndOfFile,
            },
        ),
    }
}

type Hierarchy = (Vec<Joint>, Vec<EndSite>, usize);

fn hierarchy(lx: &mut Lexer<'_>) -> Result<Hierarchy, BvhError> {
    lx.expect_keyword("HIERARCHY", "`HIERARCHY`")?;
    let mut joints: Vec<Joint> = Vec::new();
    let mut end_sites: Vec<EndSite> = Vec::new();
    let mut channel_count = 0usize;
    // The joints whose `{` is open, innermost last.
    let mut open: Vec<usize> = Vec::new();
    loop {
        let t = lx.next_word();
        let Some(&parent) = open.last() else {
            let root = match t {
                Some(t) if t.is("ROOT") => t,
                Some(t) if t.is("MOTION") && !joints.is_empty() => break,
                _ if joints.is_empty() => return Err(expected(lx, t, "`ROOT`")),
                _ => return Err(expected(lx, t, "`ROOT` or `MOTION`")),
            };
            check_count(lx, root.pos, joints.len() + end_sites.len())?;
            let j = joint(lx, "ROOT", None, &mut channel_count)?;
            open.push(joints.len());
            joints.push(j);
            continue;
        };
        match t {
            Some(t) if t.is("JOINT") => {
                check_count(lx, t.pos, joints.len() + end_sites.len())?;
                let j = joint(lx, "JOINT", Some(parent), &mut channel_count)?;
                open.push(joints.len());
                joints.push(j);
            }
            Some(t) if t.is("End") => {
                check_count(lx, t.pos, joints.len() + end_sites.len())?;
                end_sites.push(end_site(lx, parent)?);
            }
            Some(t) if t.text == "}" => {
                open.pop();
            }
            t => return Err(expected(lx, t, "`JOINT`, `End Site` or `}`")),
        }
    }
    Ok((joints, end_sites, channel_count))
}

fn check_count(lx: &Lexer<'_>, pos: Pos, count: usize) -> Result<(), BvhError> {
    if count >= MAX_JOINTS {
        Err(lx.error(pos, Problem::TooManyJoints))
    } else {
        Ok(())
    }
}

/// Reads the rest of a `ROOT` or `JOINT` block's header: name, `{`, `OFFSET`, `CHANNELS`.
fn joint(
    lx: &mut Lexer<'_>,
    keyword_name: &'static str,
    parent: Option<usize>,
    channel_count: &mut usize,
) -> Result<Joint, BvhError> {
    // The name is the rest of the line, up to a `{` written on the same line.
    let after_keyword = lx.here();
    let mut words: Vec<&str> = Vec::new();
    let mut brace = false;
    while let Some(w) = lx.word_on_line() {
        if w.text == "{" {
            brace = true;
            break;
        }
        words.push(w.text);
    }
    if words.is_empty() {
        return Err(lx.error(
            after_keyword,
            Problem::MissingName {
                keyword: keyword_name,
            },
        ));
    }
    let name = words.join("_");
    if !brace {
        let t = lx.next_word();
        if t.map(|t| t.text) != Some("{") {
            return Err(expected(lx, t, "`{`"));
        }
    }
    lx.expect_keyword("OFFSET", "`OFFSET`")?;
    let offset = glam::DVec3::new(number(lx)?, number(lx)?, number(lx)?);
    let channels_word = lx.expect_keyword("CHANNELS", "`CHANNELS`")?;
    let count_word = lx.expect_word("a channel count")?;
    let count = match count_word.text {
        "0" => 0,
        "3" => 3,
        "6" => 6,
        other => {
            return Err(lx.error(
                count_word.pos,
                Problem::ChannelCount {
                    found: super::error::quote(other),
                },
            ))
        }
    };
    let first_channel = *channel_count;
    let mut channels = Vec::with_capacity(count);
    let mut position = [usize::MAX; 3];
    let mut rotation_axes = Vec::with_capacity(3);
    let mut rotation_index = [usize::MAX; 3];
    for k in 0..count {
        let w = lx.expect_word("a channel name")?;
        let Some(c) = Channel::from_name(w.text) else {
            return Err(lx.error(
                w.pos,
                Problem::UnknownChannel {
                    found: Found::token(w.text),
                },
            ));
        };
        if channels.contains(&c) {
            return Err(lx.error(w.pos, Problem::RepeatedChannel { channel: c.name() }));
        }
        let index = first_channel + k;
        match c {
            Channel::Position(a) => position[a.index()] = index,
            Channel::Rotation(a) => {
                rotation_index[rotation_axes.len()] = index;
                rotation_axes.push(a);
            }
        }
        channels.push(c);
    }
    let positions = position.iter().filter(|&&i| i != usize::MAX).count();
    for (kind, found) in [("position", positions), ("rotation", rotation_axes.len())] {
        if found != 0 && found != 3 {
            return Err(lx.error(channels_word.pos, Problem::PartialChannels { kind, found }));
        }
    }
    *channel_count += count;
    let rotation = match rotation_axes[..] {
        [a, b, c] => RotationOrder::from_axes([a, b, c]).map(|o| (o.axes(), rotation_index)),
        _ => None,
    };
    Ok(Joint {
        name,
        parent,
        offset,
        channels,
        first_channel,
        position: (positions == 3).then_some(position),
        rotation,
    })
}

/// Reads an `End Site` block after its `End` word.
fn end_site(lx: &mut Lexer<'_>, parent: usize) -> Result<EndSite, BvhError> {
    let site = lx.next_word();
    if !site.is_some_and(|t| t.is("Site")) {
        return Err(expected(lx, site, "`Site` after `End`"));
    }
    // Some exporters write a name after `End Site`; like Blender, ignore the rest of the line.
    let mut brace = false;
    while let Some(w) = lx.word_on_line() {
        if w.text == "{" {
            brace = true;
            break;
        }
    }
    if !brace {
        let t = lx.next_word();
        if t.map(|t| t.text) != Some("{") {
            return Err(expected(lx, t, "`{`"));
        }
    }
    lx.expect_keyword("OFFSET", "`OFFSET`")?;
    let offset = glam::DVec3::new(number(lx)?, number(lx)?, number(lx)?);
    let t = lx.next_word();
    if t.map(|t| t.text) != Some("}") {
        return Err(expected(lx, t, "`}` closing the End Site"));
    }
    Ok(EndSite { parent, offset })
}

/// Reads a label such as `Frames:` (`label` lowercase, without spaces; the file may split it
/// into words and join the value to it, as in `Frames:120`) and returns the value's word.
fn labelled<'a>(
    lx: &mut Lexer<'a>,
    label: &'static str,
    expected_label: &'static str,
) -> Result<Token<'a>, BvhError> {
    let mut matched = 0;
    loop {
        let t = lx.next_word();
        let Some(t) = t else {
            return Err(expected(lx, None, expected_label));
        };
        let need = &label.as_bytes()[matched..];
        let word = t.text.as_bytes();
        if word.len() <= need.len() && need[..word.len()].eq_ignore_ascii_case(word) {
            matched += word.len();
            if matched == label.len() {
                return lx.expect_word("a number");
            }
        } else if word.len() > need.len() && word[..need.len()].eq_ignore_ascii_case(need) {
            // The bytes matched are ASCII, so the value starts on a character boundary.
            return Ok(Token {
                text: &t.text[need.len()..],
                pos: Pos {
                    offset: t.pos.offset + need.len(),
                    ..t.pos
                },
            });
        } else {
            return Err(expected(lx, Some(t), expected_label));
        }
    }
}

/// The `MOTION` section as read.
struct Motion {
    frames: usize,
    frame_time: f64,
    values: Vec<f64>,
    /// The `Frames:` line and the warning, when the lines do not match the declared count.
    count_mismatch: Option<(usize, WarningKind)>,
}

fn motion(lx: &mut Lexer<'_>, channels: usize) -> Result<Motion, BvhError> {
    let frames_word = labelled(lx, "frames:", "`Frames:`")?;
    let declared: u64 = frames_word
        .text
        .bytes()
        .all(|b| b.is_ascii_digit())
        .then(|| frames_word.text.parse().ok())
        .flatten()
        .ok_or_else(|| {
            lx.error(
                frames_word.pos,
                Problem::BadFrameCount {
                    found: Found::token(frames_word.text),
                },
            )
        })?;
    if channels == 0 && declared > 0 {
        return Err(lx.error(frames_word.pos, Problem::FramesWithoutChannels { declared }));
    }
    let time_word = labelled(lx, "frametime:", "`Frame Time:`")?;
    let frame_time = parse_number(time_word.text).map_err(|p| lx.error(time_word.pos, p))?;
    if frame_time <= 0.0 {
        return Err(lx.error(
            time_word.pos,
            Problem::BadFrameTime {
                found: super::error::quote(time_word.text),
            },
        ));
    }
    if let Some(t) = lx.word_on_line() {
        return Err(lx.error(
            t.pos,
            Problem::TrailingAfterFrameTime {
                found: Found::token(t.text),
            },
        ));
    }
    // Each value takes at least one character and one separator (the last one, only one).
    let remaining = lx.remaining() as u128;
    let affordable = remaining / 2 + 1;
    let wanted = declared as u128 * channels as u128;
    let mut values: Vec<f64> = Vec::with_capacity(wanted.min(affordable) as usize);
    let mut frame = 0usize;
    let mut first_extra = None;
    loop {
        lx.skip_whitespace();
        if lx.at_end() {
            break;
        }
        if frame as u64 == declared {
            first_extra = Some(lx.here().line);
        }
        let mut count = 0usize;
        while let Some(w) = lx.word_on_line() {
            if count == channels {
                return Err(lx.error(
                    w.pos,
                    Problem::LongFrame {
                        frame,
                        expected: channels,
                    },
                ));
            }
            values.push(parse_number(w.text).map_err(|p| lx.error(w.pos, p))?);
            count += 1;
        }
        if count < channels {
            return Err(lx.error(
                lx.here(),
                Problem::ShortFrame {
                    frame,
                    found: count,
                    expected: channels,
                },
            ));
        }
        frame += 1;
    }
    let count_mismatch = (frame as u64 != declared).then_some((
        frames_word.pos.line,
        WarningKind::FrameCount {
            declared,
            found: frame,
            first_extra,
        },
    ));
    Ok(Motion {
        frames: frame,
        frame_time,
        values,
        count_mismatch,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_the_forms_files_use() {
        for (text, value) in [
            (".0083333", 0.0083333),
            ("-0", 0.0),
            ("1e-5", 1e-5),
            ("-1.5E+2", -150.0),
            ("+3", 3.0),
            ("5.", 5.0),
            ("-.25", -0.25),
        ] {
            assert_eq!(parse_number(text), Ok(value), "{text}");
        }
        assert!(parse_number("-0").unwrap().is_sign_positive());
        for text in [
            "inf",
            "NaN",
            "-infinity",
            "1.#IND",
            "0x10",
            "1,5",
            "--1",
            "e5",
            ".",
        ] {
            assert!(
                matches!(parse_number(text), Err(Problem::NotANumber { .. })),
                "{text}"
            );
        }
        for text in ["1e400", "-2e10", "99999999999"] {
            assert!(
                matches!(parse_number(text), Err(Problem::OutOfRange { .. })),
                "{text}"
            );
        }
    }
}
