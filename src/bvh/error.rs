//! Errors raised while reading BVH files and writing them.
//!
//! A reading error names the file, the line and column where the problem starts, and what is
//! wrong in plain words ("line 12, column 5: expected `{`, found `OFFSET`"), so the CLI prints it
//! as one line. The problem itself is a typed [`Problem`], so callers and tests can match on it
//! without parsing the message.

use std::fmt;
use std::path::PathBuf;

/// The largest magnitude a BVH number may have. Keeping values this small guarantees that forward
/// kinematics over the largest accepted hierarchy ([`MAX_JOINTS`] deep) stays finite, even in the
/// `f32` model and in squared distances.
pub const MAX_ABS_VALUE: f64 = 1e10;

/// The most joints and End Sites a hierarchy may have. Real skeletons have tens to hundreds; the
/// limit bounds memory and time for hostile files.
pub const MAX_JOINTS: usize = 100_000;

/// Longest excerpt of the file quoted in a message.
const QUOTE_CHARS: usize = 40;

/// A problem with a BVH file.
#[derive(Debug, thiserror::Error)]
pub enum BvhError {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", file.display())]
    Io {
        /// The file concerned.
        file: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not a BVH file rigpose can use.
    #[error("{}: line {line}, column {column}: {problem}", file.display())]
    Syntax {
        /// The file concerned.
        file: PathBuf,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column (in characters; a tab counts as one).
        column: usize,
        /// What is wrong.
        problem: Problem,
    },
}

impl BvhError {
    /// The typed problem of a syntax error (`None` for I/O errors).
    pub fn problem(&self) -> Option<&Problem> {
        match self {
            BvhError::Syntax { problem, .. } => Some(problem),
            BvhError::Io { .. } => None,
        }
    }

    /// The 1-based line and column of a syntax error (`None` for I/O errors).
    pub fn line_column(&self) -> Option<(usize, usize)> {
        match self {
            BvhError::Syntax { line, column, .. } => Some((*line, *column)),
            BvhError::Io { .. } => None,
        }
    }
}

/// What the reader met where it expected something else.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Found {
    /// A word of the file (quoted, shortened when long).
    Token(String),
    /// The end of a line.
    EndOfLine,
    /// The end of the file.
    EndOfFile,
}

impl Found {
    /// A token of the file, shortened to a readable excerpt.
    pub fn token(text: &str) -> Found {
        Found::Token(quote(text))
    }
}

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Found::Token(t) => write!(f, "`{t}`"),
            Found::EndOfLine => f.write_str("the end of the line"),
            Found::EndOfFile => f.write_str("the end of the file"),
        }
    }
}

/// Shortens `text` to [`QUOTE_CHARS`] characters and escapes control characters, so a message
/// stays one readable line whatever the file holds.
pub(crate) fn quote(text: &str) -> String {
    let mut out: String = text
        .chars()
        .take(QUOTE_CHARS)
        .flat_map(char::escape_debug)
        .collect();
    if text.chars().nth(QUOTE_CHARS).is_some() {
        out.push('…');
    }
    out
}

/// What is wrong with a BVH file, at the position its [`BvhError::Syntax`] gives.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Problem {
    /// The file is not UTF-8 text.
    #[error("the file is not UTF-8 text")]
    NotUtf8,
    /// Something other than what the grammar allows here.
    #[error("expected {expected}, found {found}")]
    Expected {
        /// What the grammar allows, e.g. "`{`".
        expected: &'static str,
        /// What the file holds.
        found: Found,
    },
    /// A word that should be a number is not one.
    #[error("expected a number, found {found}")]
    NotANumber {
        /// The word.
        found: Found,
    },
    /// A number too large to be a coordinate, angle or time.
    #[error("`{found}` is out of range: BVH numbers must lie within ±1e10")]
    OutOfRange {
        /// The number as written.
        found: String,
    },
    /// `ROOT` or `JOINT` without a name.
    #[error("expected a joint name after `{keyword}`")]
    MissingName {
        /// `ROOT` or `JOINT`.
        keyword: &'static str,
    },
    /// A `CHANNELS` count other than 0, 3 or 6.
    #[error("a joint has 0, 3 or 6 channels, found `{found}`")]
    ChannelCount {
        /// The count as written.
        found: String,
    },
    /// A word that is not one of the six channel names.
    #[error(
        "expected a channel (Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation), found {found}"
    )]
    UnknownChannel {
        /// The word.
        found: Found,
    },
    /// The same channel twice in one joint.
    #[error("channel `{channel}` appears twice in this joint")]
    RepeatedChannel {
        /// The channel's name.
        channel: &'static str,
    },
    /// A joint with some but not all position (or rotation) axes.
    #[error("a joint's {kind} channels come as all three axes or none; this joint has {found}")]
    PartialChannels {
        /// "position" or "rotation".
        kind: &'static str,
        /// How many of that kind it has.
        found: usize,
    },
    /// More joints and End Sites than [`MAX_JOINTS`].
    #[error("the hierarchy has more than {MAX_JOINTS} joints and End Sites")]
    TooManyJoints,
    /// `Frames:` is not a whole number.
    #[error("expected the frame count (a whole number), found {found}")]
    BadFrameCount {
        /// The word.
        found: Found,
    },
    /// `Frame Time:` is not a positive number.
    #[error("the frame time must be a positive number of seconds, found `{found}`")]
    BadFrameTime {
        /// The number as written.
        found: String,
    },
    /// Frames declared for a hierarchy without channels (frame lines would be empty).
    #[error("the hierarchy has no channels, so `Frames:` must be 0, found {declared}")]
    FramesWithoutChannels {
        /// The declared frame count.
        declared: u64,
    },
    /// Something after the frame time on its line.
    #[error("expected the end of the line after the frame time, found {found}")]
    TrailingAfterFrameTime {
        /// The word.
        found: Found,
    },
    /// A frame line with fewer values than the hierarchy has channels.
    #[error("frame {frame} has {found} values, but the hierarchy has {expected} channels")]
    ShortFrame {
        /// 0-based frame index.
        frame: usize,
        /// Values on the line.
        found: usize,
        /// The hierarchy's channel count.
        expected: usize,
    },
    /// A frame line with more values than the hierarchy has channels.
    #[error("frame {frame} has more than the hierarchy's {expected} channels")]
    LongFrame {
        /// 0-based frame index.
        frame: usize,
        /// The hierarchy's channel count.
        expected: usize,
    },
}

/// Something a BVH file gets wrong that does not stop it from being read: the reader returns it
/// beside the document ([`super::BvhFile::warnings`]) for the caller to show.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}: line {line}: {kind}", file.display())]
pub struct BvhWarning {
    /// The file concerned.
    pub file: PathBuf,
    /// 1-based line the warning is about.
    pub line: usize,
    /// What is wrong.
    pub kind: WarningKind,
}

/// What a [`BvhWarning`] is about.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WarningKind {
    /// The motion has more or fewer frame lines than `Frames:` declares (the warning's line is
    /// the `Frames:` line). Every line present is read, as Blender's importer does: exporters
    /// such as MotionBuilder write one line more than they declare.
    FrameCount {
        /// The declared frame count.
        declared: u64,
        /// Frame lines read.
        found: usize,
        /// The 1-based line of the first frame past the declared count, if there are more.
        first_extra: Option<usize>,
    },
}

impl fmt::Display for WarningKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WarningKind::FrameCount {
                declared,
                found,
                first_extra,
            } => {
                let s = if *declared == 1 { "" } else { "s" };
                let follow = if *found == 1 { "follows" } else { "follow" };
                write!(
                    f,
                    "`Frames:` declares {declared} frame{s} but {found} {follow}"
                )?;
                if let Some(line) = first_extra {
                    write!(f, " (the first past the count on line {line})")?;
                }
                write!(f, "; reading {found}")
            }
        }
    }
}

/// A frame index past the end of the motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("frame {frame} does not exist: the motion has {frames} frames (0 to {last})", last = .frames.saturating_sub(1))]
pub struct FrameOutOfRange {
    /// The requested 0-based frame.
    pub frame: usize,
    /// The number of frames.
    pub frames: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quotes_are_short_and_escaped() {
        assert_eq!(quote("OFFSET"), "OFFSET");
        assert_eq!(quote("a\u{7}b"), "a\\u{7}b");
        let long = "x".repeat(100);
        assert_eq!(quote(&long).chars().count(), QUOTE_CHARS + 1);
    }

    #[test]
    fn messages_name_file_line_column_and_problem() {
        let e = BvhError::Syntax {
            file: PathBuf::from("walk.bvh"),
            line: 12,
            column: 5,
            problem: Problem::Expected {
                expected: "`{`",
                found: Found::token("OFFSET"),
            },
        };
        assert_eq!(
            e.to_string(),
            "walk.bvh: line 12, column 5: expected `{`, found `OFFSET`"
        );
    }
}
