//! File names the check run gives its evidence.

/// A file-name-safe version of a case name: ASCII letters, digits, `-`, `_` and `.` are kept,
/// everything else becomes `_`.
pub(super) fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}
