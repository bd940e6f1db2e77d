//! The HTML review report of a run: one self-contained file that opens offline in a browser,
//! with no server and no network.
//!
//! Every result appears, failures first (then missing goldens, errors, blessed, passing), each
//! with its figures (pixels differing, percent, largest delta, anti-aliased and ignored pixels,
//! the tolerance) and the command that re-blesses it. A failing image case shows expected,
//! actual and diff side by side, and a slider (drag to wipe from expected to actual) with a
//! button that flips between the two.
//!
//! Images are inlined as `data:` URIs, so the file can be moved, attached or uploaded alone.
//! A failing case inlines its three images (the slider reuses expected and actual: the page's
//! script copies their sources); a passing case inlines its golden (its render
//! matched it within the tolerance) while the report stays under [`INLINE_BUDGET`] bytes of
//! images, and links it by a path relative to the report after that, so a suite of many
//! hundreds of cases stays a file a browser opens quickly. The page has no timestamps: the same
//! results give the same bytes.

use std::fmt::Write;
use std::path::Path;

use base64::Engine as _;

use super::junit::attachment_path;
use super::result::{CaseResult, CaseStatus};

/// Bytes of images (before base64) inlined for passing cases; failing cases are always inlined.
pub const INLINE_BUDGET: usize = 32 << 20;

/// What the report says about the run as a whole.
#[derive(Debug, Clone)]
pub struct ReportContext<'a> {
    /// The manifest as the user named it (the re-bless commands use it as given).
    pub manifest: &'a Path,
    /// Where the report is written (links are relative to its folder).
    pub report: &'a Path,
}

/// Text safe in HTML content and attribute values.
fn esc(s: &str) -> String {
    // Inlined images (base64) and most names need nothing escaped: one pass over the bytes.
    let plain = |b: &u8| !b"&<>\"'".contains(b) && (*b >= b' ' || *b == b'\n' || *b == b'\t');
    if s.bytes().all(|b| plain(&b)) {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c if c < ' ' && c != '\n' && c != '\t' => {}
            c => out.push(c),
        }
    }
    out
}

/// A word for the shell: as it is when it is plainly safe, else in single quotes.
pub fn shell_word(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./@:=+,".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// The command that re-blesses the case `case` of `manifest`.
pub fn rebless_command(manifest: &Path, case: &str) -> String {
    format!(
        "rigpose check {} --bless --case {}",
        shell_word(&manifest.display().to_string()),
        shell_word(case)
    )
}

/// The order results are listed in: what needs looking at first.
fn rank(status: &CaseStatus) -> u8 {
    match status {
        CaseStatus::Fail => 0,
        CaseStatus::Missing => 1,
        CaseStatus::Error => 2,
        CaseStatus::Blessed => 3,
        CaseStatus::Pass => 4,
    }
}

/// How an image is placed in the page.
enum Source {
    /// Inlined.
    Data(String),
    /// Linked, relative to the report.
    Link(String),
    /// Not available (with why).
    None(&'static str),
}

fn data_uri(bytes: &[u8]) -> String {
    format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

/// The HTML report of `results`.
pub fn html_report(results: &[CaseResult], context: &ReportContext) -> String {
    let mut order: Vec<&CaseResult> = results.iter().collect();
    order.sort_by_key(|r| rank(&r.status));
    let count = |s: CaseStatus| results.iter().filter(|r| r.status == s).count();
    let report_dir = context
        .report
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut budget = INLINE_BUDGET;
    let mut body = String::new();
    for r in &order {
        let failing = matches!(r.status, CaseStatus::Fail | CaseStatus::Missing);
        let read = |p: Option<&std::path::PathBuf>| -> Option<Vec<u8>> { std::fs::read(p?).ok() };
        let mut image = |path: Option<&std::path::PathBuf>, always: bool| -> Source {
            let Some(p) = path else {
                return Source::None("none");
            };
            if !p.exists() {
                return Source::None("missing");
            }
            if !always {
                let size = std::fs::metadata(p).map(|m| m.len() as usize).unwrap_or(0);
                if size > budget {
                    let link = attachment_path(p, Some(report_dir));
                    return Source::Link(link.display().to_string());
                }
                budget -= size;
            }
            match read(Some(p)) {
                Some(bytes) => Source::Data(data_uri(&bytes)),
                None => Source::None("unreadable"),
            }
        };
        let golden = Some(&r.golden);
        let (expected, actual, diff) = match r.status {
            // Joint and rig cases compare numbers: their figures say what differs.
            _ if !is_image(&r.golden) => (
                Source::None("none"),
                Source::None("none"),
                Source::None("none"),
            ),
            CaseStatus::Fail | CaseStatus::Missing => (
                image(golden, true),
                image(r.actual.as_ref(), true),
                image(r.diff.as_ref(), true),
            ),
            CaseStatus::Pass | CaseStatus::Blessed if is_image(&r.golden) => (
                image(golden, false),
                Source::None("same"),
                Source::None("none"),
            ),
            _ => (
                Source::None("none"),
                Source::None("none"),
                Source::None("none"),
            ),
        };
        case_section(&mut body, r, failing, expected, actual, diff, context);
    }
    let mut page = String::new();
    let _ = write!(
        page,
        r#"<!DOCTYPE html>
<html lang="en" data-rigpose-images="pending">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>rigpose check: {manifest}</title>
<style>{STYLE}</style>
</head>
<body>
<header>
<h1>rigpose check <code>{manifest}</code></h1>
<p class="summary">{total} result(s): <b class="fail">{failed} failed</b>, <b class="missing">{missing} missing</b>, <b class="error">{errors} error(s)</b>, {blessed} blessed, <b class="pass">{passed} passed</b></p>
<p class="hint">Failures first. Drag a slider to wipe from expected to actual, or flip between them; the diff shows differences red, anti-aliasing yellow, ignored pixels hatched blue.</p>
</header>
<main>
{body}</main>
<script>{SCRIPT}</script>
</body>
</html>
"#,
        manifest = esc(&context.manifest.display().to_string()),
        total = results.len(),
        failed = count(CaseStatus::Fail),
        missing = count(CaseStatus::Missing),
        errors = count(CaseStatus::Error),
        blessed = count(CaseStatus::Blessed),
        passed = count(CaseStatus::Pass),
    );
    page
}

fn is_image(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

fn img(out: &mut String, source: &Source, class: &str, alt: &str) {
    match source {
        Source::Data(uri) | Source::Link(uri) => {
            let _ = write!(
                out,
                r#"<img class="{class}" alt="{}" src="{}">"#,
                esc(alt),
                esc(uri)
            );
        }
        Source::None(why) => {
            let _ = write!(out, r#"<div class="noimage {class}">{}</div>"#, esc(why));
        }
    }
}

/// Expected, actual and diff side by side, each with its caption.
fn three_figures(out: &mut String, sources: [&Source; 3], names: &(String, String, String)) {
    out.push_str("<div class=\"images\">\n");
    let alts = [&names.0, &names.1, &names.2];
    let captions = ["expected (golden)", "actual (render)", "diff"];
    for (k, class) in ["expected", "actual", "diff"].into_iter().enumerate() {
        out.push_str("<figure>");
        img(out, sources[k], class, alts[k]);
        let _ = writeln!(out, "<figcaption>{}</figcaption></figure>", captions[k]);
    }
    out.push_str("</div>\n");
}

fn case_section(
    out: &mut String,
    r: &CaseResult,
    failing: bool,
    expected: Source,
    actual: Source,
    diff: Source,
    context: &ReportContext,
) {
    let status = match r.status {
        CaseStatus::Pass => "pass",
        CaseStatus::Fail => "fail",
        CaseStatus::Missing => "missing",
        CaseStatus::Blessed => "blessed",
        CaseStatus::Error => "error",
    };
    let open = if failing || r.status == CaseStatus::Error {
        " open"
    } else {
        ""
    };
    let _ = write!(
        out,
        r#"<section class="case {status}" id="{id}" data-status="{status}">
<details{open}><summary><span class="badge {status}">{status}</span> <span class="name">{name}</span> <span class="message">{message}</span></summary>
"#,
        id = esc(&format!(
            "case-{}",
            r.name
                .chars()
                .map(|c| if c.is_whitespace() { '_' } else { c })
                .collect::<String>()
        )),
        name = esc(&r.name),
        message = esc(&r.message),
    );
    let names = (
        format!("{}: expected", r.name),
        format!("{}: actual", r.name),
        format!("{}: diff", r.name),
    );
    if failing && matches!(expected, Source::Data(_)) && matches!(actual, Source::Data(_)) {
        three_figures(out, [&expected, &actual, &diff], &names);
        // The slider shows the same two images: the page's script copies their sources from
        // the figures above, so each image is inlined once.
        let _ = write!(
            out,
            r#"<div class="wipe"><div class="stack"><img class="under" alt="{alt_e}" data-copy="expected"><img class="over" alt="{alt_a}" data-copy="actual"></div>
<label>expected <input type="range" min="0" max="100" value="50" aria-label="wipe from expected to actual"> actual</label> <button type="button" class="flip">flip expected / actual</button></div>
"#,
            alt_e = esc(&names.0),
            alt_a = esc(&names.1),
        );
    } else if failing && !is_image(&r.golden) {
        // A joint or rig case: no images; the figures below say what differs.
    } else if failing {
        // A missing golden (or a size mismatch without a diff): what there is.
        three_figures(out, [&expected, &actual, &diff], &names);
    } else if !matches!(expected, Source::None(_)) {
        out.push_str("<div class=\"images\">\n<figure>");
        img(out, &expected, "expected", &names.0);
        out.push_str(
            "<figcaption>golden (the render matched it within the tolerance)</figcaption></figure>\n</div>\n",
        );
    }
    out.push_str("<table class=\"figures\">\n");
    let mut row = |k: &str, v: String| {
        let _ = writeln!(out, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(&v));
    };
    if let Some(s) = &r.stats {
        row(
            "pixels differing",
            format!(
                "{} of {}",
                s.diff_pixels,
                s.width as u64 * s.height as u64 - s.ignored_pixels
            ),
        );
        row("percent", format!("{:.4}%", s.diff_percent));
        row("max delta", format!("{:.4}", s.max_delta));
        row("anti-aliased pixels", s.aa_pixels.to_string());
        row("ignored pixels", s.ignored_pixels.to_string());
        row("size", format!("{}x{}", s.width, s.height));
    }
    if let Some(t) = &r.tolerance {
        row("tolerance", t.describe());
    }
    row("golden", r.golden.display().to_string());
    for p in r.evidence() {
        row("evidence", p.display().to_string());
    }
    for w in &r.warnings {
        row("warning", w.clone());
    }
    for n in &r.notes {
        row("note", n.clone());
    }
    if let Some(j) = &r.joints {
        row("joints compared", j.compared.to_string());
        row("worst position", format!("{:.3e} × size", j.worst_position));
        row("worst rotation", format!("{:.4}°", j.worst_rotation_deg));
        for m in &j.mismatches {
            row("structure", m.clone());
        }
        for e in &j.worst {
            row(
                "joint beyond tolerance",
                format!(
                    "{} (frame {}): moved {:.6} ({:.2e} × size), turned {:.4}°",
                    e.joint, e.frame, e.position, e.position_relative, e.rotation_deg
                ),
            );
        }
    }
    out.push_str("</table>\n");
    if let Some(d) = r.rig.as_ref().filter(|d| !d.equal) {
        let _ = writeln!(
            out,
            "<pre class=\"rig-diff\">{}</pre>",
            esc(d.to_text().trim_end())
        );
    }
    if let Some(l) = r.lint.as_ref() {
        let mut lines: Vec<String> = l.new.iter().map(|f| format!("new {f}")).collect();
        lines.extend(l.fixed.iter().map(|k| format!("gone {k}")));
        if !lines.is_empty() {
            let _ = writeln!(
                out,
                "<pre class=\"rig-diff\">{}</pre>",
                esc(&lines.join("\n"))
            );
        }
    }
    let command = rebless_command(context.manifest, &r.case);
    let _ = write!(
        out,
        "<p class=\"bless\">re-bless: <code class=\"command\">{}</code></p>\n</details>\n</section>\n",
        esc(&command)
    );
}

const STYLE: &str = r#"
body { font: 14px/1.4 system-ui, sans-serif; margin: 0; background: #f4f4f4; color: #222; }
header { background: #fff; padding: 12px 20px; border-bottom: 1px solid #ccc; position: sticky; top: 0; z-index: 2; }
h1 { font-size: 18px; margin: 0 0 4px; }
.summary b.fail, .badge.fail { color: #fff; background: #c62828; }
.summary b.missing, .badge.missing { color: #fff; background: #ef6c00; }
.summary b.error, .badge.error { color: #fff; background: #6a1b9a; }
.summary b.pass, .badge.pass { color: #fff; background: #2e7d32; }
.badge.blessed { color: #fff; background: #1565c0; }
.summary b, .badge { padding: 1px 6px; border-radius: 3px; font-weight: 600; }
.hint { color: #555; margin: 4px 0 0; }
main { padding: 12px 20px; }
.case { background: #fff; border: 1px solid #ddd; border-radius: 4px; margin: 0 0 10px; }
.case.fail { border-left: 5px solid #c62828; }
.case.missing { border-left: 5px solid #ef6c00; }
.case.error { border-left: 5px solid #6a1b9a; }
summary { cursor: pointer; padding: 8px 10px; }
.name { font-weight: 600; font-family: ui-monospace, monospace; }
.message { color: #555; }
.images { display: flex; flex-wrap: wrap; gap: 12px; padding: 0 10px; }
figure { margin: 0; }
figure img, .stack img { display: block; max-width: 100%; image-rendering: pixelated; border: 1px solid #bbb; background: #fff; }
figcaption { text-align: center; color: #555; }
.noimage { width: 128px; height: 128px; display: flex; align-items: center; justify-content: center; border: 1px dashed #bbb; color: #888; }
.wipe { padding: 10px; }
.stack { position: relative; display: inline-block; }
.stack img.over { position: absolute; left: 0; top: 0; clip-path: inset(0 0 0 50%); }
.stack.show-expected img.over { clip-path: inset(0 0 0 100%); }
pre.rig-diff { overflow-x: auto; background: #fff; padding: 8px; }
.stack.show-actual img.over { clip-path: inset(0 0 0 0); }
table.figures { border-collapse: collapse; margin: 8px 10px; }
table.figures th { text-align: left; padding: 1px 12px 1px 0; color: #555; font-weight: normal; }
table.figures td { font-family: ui-monospace, monospace; }
.bless { padding: 0 10px 10px; }
code.command { background: #eee; padding: 2px 4px; user-select: all; }
"#;

const SCRIPT: &str = r#"
document.querySelectorAll('.wipe').forEach(function (w) {
  var section = w.closest('section');
  w.querySelectorAll('img[data-copy]').forEach(function (img) {
    var from = section && section.querySelector('figure img.' + img.getAttribute('data-copy'));
    if (from) img.src = from.src;
  });
  var stack = w.querySelector('.stack'), over = w.querySelector('img.over');
  var range = w.querySelector('input[type=range]'), flip = w.querySelector('button.flip');
  range.addEventListener('input', function () {
    stack.classList.remove('show-expected', 'show-actual');
    over.style.clipPath = 'inset(0 0 0 ' + range.value + '%)';
  });
  flip.addEventListener('click', function () {
    over.style.clipPath = '';
    var actual = !stack.classList.contains('show-actual');
    stack.classList.toggle('show-actual', actual);
    stack.classList.toggle('show-expected', !actual);
  });
});
// For automated checks: how many images decoded (N of M) as the root element's
// data-rigpose-images, and each case's own as its data-images-decoded.
(function () {
  var imgs = Array.prototype.slice.call(document.images);
  Promise.all(imgs.map(function (img) {
    return img.decode().then(function () { return img.naturalWidth > 0; }, function () { return false; });
  })).then(function (ok) {
    var good = ok.filter(Boolean).length;
    document.documentElement.setAttribute('data-rigpose-images', good + '/' + imgs.length);
    document.querySelectorAll('section.case').forEach(function (s) {
      var own = Array.prototype.slice.call(s.querySelectorAll('img'));
      var decoded = own.filter(function (img) { return ok[imgs.indexOf(img)]; }).length;
      s.setAttribute('data-images-decoded', decoded + '/' + own.length);
    });
  });
})();
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shell_words_are_quoted_when_they_need_it() {
        assert_eq!(shell_word("samples/check.toml"), "samples/check.toml");
        assert_eq!(shell_word("a b"), "'a b'");
        assert_eq!(shell_word("it's"), r"'it'\''s'");
        assert_eq!(shell_word(""), "''");
        assert_eq!(
            rebless_command(Path::new("my suite/check.toml"), "walk"),
            "rigpose check 'my suite/check.toml' --bless --case walk"
        );
        assert_eq!(
            esc("<a href=\"x\">&'</a>"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;"
        );
    }
}
