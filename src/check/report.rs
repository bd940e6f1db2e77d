//! The HTML review report of a run: one self-contained file that opens offline in a browser,
//! with no server and no network.
//!
//! Every result appears, failures first (then missing goldens, errors, blessed, passing), each
//! with its figures (pixels differing, percent, largest delta, anti-aliased and ignored pixels,
//! the tolerance) and the command that re-blesses it. A failing image case shows expected,
//! actual and diff side by side, and a slider (drag to wipe from expected to actual) with a
//! button that flips between the two. Every image zooms (fit, 1:1, 2×, 4×, 8×, and Ctrl +
//! wheel) and pans (drag), drawn pixelated when enlarged; the images of one case zoom and pan
//! together. The changed regions' boxes are drawn over the diff and listed with their pixel
//! counts (a row zooms to its box); a failing joint or rig case lists the joints that moved.
//! All of it is the page's own inline script and style: nothing is fetched.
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
use super::result::{CaseResult, CaseStatus, MovedJoints};
use crate::image::regions::ChangedRegions;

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
<p class="hint">Failures first. Zoom a case's images with its buttons or Ctrl + wheel, drag to pan: its images zoom and pan together. Drag a slider to wipe from expected to actual, or flip between them; the diff shows differences red, anti-aliasing yellow, ignored pixels hatched blue, and boxes around the changed regions (click a region's row to zoom to it).</p>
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

/// An image in a view that zooms and pans (with `overlay` over it, in the image's pixels), or
/// why there is none.
fn img(out: &mut String, source: &Source, class: &str, alt: &str, overlay: &str) {
    match source {
        Source::Data(uri) | Source::Link(uri) => {
            let _ = write!(
                out,
                r#"<div class="view"><div class="pane"><img class="{class}" alt="{}" src="{}" draggable="false">{overlay}</div></div>"#,
                esc(alt),
                esc(uri)
            );
        }
        Source::None(why) => {
            let _ = write!(out, r#"<div class="noimage {class}">{}</div>"#, esc(why));
        }
    }
}

/// The zoom buttons of a case's images (the page's script makes them work).
const ZOOM_BAR: &str = r#"<div class="zoom" role="toolbar" aria-label="zoom">zoom <button type="button" data-zoom="fit">fit</button><button type="button" data-zoom="1">1:1</button><button type="button" data-zoom="2">2×</button><button type="button" data-zoom="4">4×</button><button type="button" data-zoom="8">8×</button> <output class="zoom-level">fit</output></div>
"#;

/// The boxes of the changed regions, over a `width` × `height` diff image: placed in percent
/// of the image, so they scale with it, and outlined outside the box, so a box of one pixel
/// leaves that pixel visible.
fn region_boxes(regions: &ChangedRegions, width: u32, height: u32) -> String {
    let mut s = String::from(r#"<div class="boxes" aria-hidden="true">"#);
    for (k, b) in regions.largest.iter().enumerate() {
        let _ = write!(
            s,
            r#"<div class="box" data-region="{n}" title="region {n}: {p} pixel(s) in {w}x{h} at {x},{y}" style="left: calc(100% * {x} / {width}); top: calc(100% * {y} / {height}); width: calc(100% * {w} / {width}); height: calc(100% * {h} / {height})"></div>"#,
            n = k + 1,
            p = b.pixels,
            x = b.x,
            y = b.y,
            w = b.width,
            h = b.height,
        );
    }
    s.push_str("</div>");
    s
}

/// The changed regions as a table, largest first; a row zooms the case's images to its box.
fn region_table(out: &mut String, regions: &ChangedRegions) {
    if regions.count == 0 {
        return;
    }
    let _ = writeln!(
        out,
        r#"<table class="regions" data-count="{count}"><caption>changed regions: {count}, largest first (boxes in image pixels, drawn over the diff; click a row to zoom to it)</caption>
<thead><tr><th>#</th><th>x</th><th>y</th><th>width</th><th>height</th><th>pixels</th></tr></thead><tbody>"#,
        count = regions.count
    );
    for (k, b) in regions.largest.iter().enumerate() {
        let _ = writeln!(
            out,
            r#"<tr class="region" tabindex="0" data-region="{n}" data-x="{x}" data-y="{y}" data-width="{w}" data-height="{h}" data-pixels="{p}"><td>{n}</td><td>{x}</td><td>{y}</td><td>{w}</td><td>{h}</td><td>{p}</td></tr>"#,
            n = k + 1,
            x = b.x,
            y = b.y,
            w = b.width,
            h = b.height,
            p = b.pixels
        );
    }
    if regions.more() > 0 {
        let _ = writeln!(
            out,
            r#"<tr class="more"><td colspan="6">+{} more (smaller) regions</td></tr>"#,
            regions.more()
        );
    }
    out.push_str("</tbody></table>\n");
}

/// The joints that moved beyond tolerance as a table, farthest first.
fn moved_table(out: &mut String, moved: &MovedJoints) {
    if moved.count == 0 {
        return;
    }
    let frames = moved.joints.iter().any(|j| j.frame.is_some());
    let _ = writeln!(
        out,
        r#"<table class="moved" data-count="{count}"><caption>joints moved beyond tolerance: {count}, farthest first (distances in the model's units; height {height:.4})</caption>
<thead><tr><th>joint</th>{frame}<th>distance</th><th>% of height</th><th>rotation</th></tr></thead><tbody>"#,
        count = moved.count,
        height = moved.height,
        frame = if frames { "<th>frame</th>" } else { "" },
    );
    for j in &moved.joints {
        let frame = match (frames, j.frame, j.time) {
            (false, _, _) => String::new(),
            (true, Some(f), Some(t)) => format!("<td>{f} ({t:.3} s)</td>"),
            (true, Some(f), None) => format!("<td>{f}</td>"),
            (true, None, _) => "<td></td>".to_string(),
        };
        let _ = writeln!(
            out,
            r#"<tr class="joint" data-joint="{name}" data-distance="{d:e}"><td>{name}</td>{frame}<td>{d:.6}</td><td>{p:.4}%</td><td>{r:.4}°</td></tr>"#,
            name = esc(&j.joint),
            d = j.distance,
            p = j.percent_of_height,
            r = j.rotation_deg,
        );
    }
    if moved.count > moved.joints.len() {
        let _ = writeln!(
            out,
            r#"<tr class="more"><td colspan="{}">+{} more</td></tr>"#,
            if frames { 5 } else { 4 },
            moved.count - moved.joints.len()
        );
    }
    out.push_str("</tbody></table>\n");
}

/// Expected, actual and diff side by side, each with its caption; `overlay` over the diff.
fn three_figures(
    out: &mut String,
    sources: [&Source; 3],
    names: &(String, String, String),
    overlay: &str,
) {
    out.push_str(ZOOM_BAR);
    out.push_str("<div class=\"images\">\n");
    let alts = [&names.0, &names.1, &names.2];
    let captions = ["expected (golden)", "actual (render)", "diff"];
    for (k, class) in ["expected", "actual", "diff"].into_iter().enumerate() {
        out.push_str("<figure>");
        img(
            out,
            sources[k],
            class,
            alts[k],
            if k == 2 { overlay } else { "" },
        );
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
    let overlay = match (&r.regions, &r.stats, &diff) {
        (Some(regions), Some(s), Source::Data(_)) if regions.count > 0 => {
            region_boxes(regions, s.width, s.height)
        }
        _ => String::new(),
    };
    if failing && matches!(expected, Source::Data(_)) && matches!(actual, Source::Data(_)) {
        three_figures(out, [&expected, &actual, &diff], &names, &overlay);
        // The slider shows the same two images: the page's script copies their sources from
        // the figures above, so each image is inlined once.
        let _ = write!(
            out,
            r#"<div class="wipe"><div class="view"><div class="pane stack"><img class="under" alt="{alt_e}" data-copy="expected" draggable="false"><img class="over" alt="{alt_a}" data-copy="actual" draggable="false"></div></div>
<label>expected <input type="range" min="0" max="100" value="50" aria-label="wipe from expected to actual"> actual</label> <button type="button" class="flip">flip expected / actual</button></div>
"#,
            alt_e = esc(&names.0),
            alt_a = esc(&names.1),
        );
    } else if failing && !is_image(&r.golden) {
        // A joint or rig case: no images; the figures below say what differs.
    } else if failing {
        // A missing golden (or a size mismatch without a diff): what there is.
        three_figures(out, [&expected, &actual, &diff], &names, "");
    } else if !matches!(expected, Source::None(_)) {
        out.push_str(ZOOM_BAR);
        out.push_str("<div class=\"images\">\n<figure>");
        img(out, &expected, "expected", &names.0, "");
        out.push_str(
            "<figcaption>golden (the render matched it within the tolerance)</figcaption></figure>\n</div>\n",
        );
    }
    if let Some(regions) = &r.regions {
        region_table(out, regions);
    }
    if let Some(moved) = &r.moved {
        moved_table(out, moved);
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
.zoom { padding: 0 10px 6px; color: #555; }
.zoom button { font: inherit; margin-left: 2px; padding: 0 6px; }
.zoom button[aria-pressed=true] { background: #333; color: #fff; }
.zoom output { font-family: ui-monospace, monospace; }
.images { display: flex; flex-wrap: wrap; gap: 12px; padding: 0 10px; }
figure { margin: 0; }
.view { display: flex; overflow: hidden; max-width: 100%; border: 1px solid #bbb; background: #fff; cursor: grab; touch-action: none; user-select: none; }
.view.ready { resize: both; }
.view.panning { cursor: grabbing; }
.pane { position: relative; flex: none; margin: auto; }
.pane img { display: block; }
.view.ready .pane img { width: 100%; height: 100%; }
.pane.enlarged img { image-rendering: pixelated; }
.boxes { position: absolute; inset: 0; pointer-events: none; }
.boxes .box { position: absolute; outline: 2px solid #e040fb; outline-offset: 1px; }
.boxes .box.hot { outline: 3px solid #00b8d4; }
figcaption { text-align: center; color: #555; }
.noimage { width: 128px; height: 128px; display: flex; align-items: center; justify-content: center; border: 1px dashed #bbb; color: #888; }
.wipe { padding: 10px; }
.wipe .view { display: inline-flex; }
.stack img.over { position: absolute; left: 0; top: 0; clip-path: inset(0 0 0 50%); }
.stack.show-expected img.over { clip-path: inset(0 0 0 100%); }
.stack.show-actual img.over { clip-path: inset(0 0 0 0); }
pre.rig-diff { overflow-x: auto; background: #fff; padding: 8px; }
table.regions, table.moved { border-collapse: collapse; margin: 8px 10px; font-family: ui-monospace, monospace; }
table.regions caption, table.moved caption { text-align: left; white-space: nowrap; font-family: system-ui, sans-serif; color: #555; }
table.regions th, table.regions td, table.moved th, table.moved td { padding: 1px 8px; border-bottom: 1px solid #eee; text-align: right; }
table.moved td:first-child, table.moved th:first-child { text-align: left; }
tr.region { cursor: pointer; }
tr.region:hover, tr.region:focus, tr.region.selected { background: #e0f7fa; }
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
// Zoom and pan. Every image sits in a view (.view > .pane > img) that shows it whole ("fit":
// up to 320 pixels a side, enlarged by a whole factor when it is smaller); the buttons set
// 1:1, 2x, 4x, 8x or fit, Ctrl (or Cmd) + wheel steps through 1, 2, 4 ... 32 around the
// pointer, dragging pans. The views of one case zoom and pan together: they keep one image
// pixel at their centres, so expected, actual, diff and the slider show the same pixels.
// Enlarged images are drawn pixelated. A row of the changed regions zooms to its box. The
// case's section says its zoom as data-zoom.
(function () {
  var LEVELS = [1, 2, 4, 8, 16, 32], MOST = 320, NEAR = 16;
  function fitOf(w, h) {
    var f = Math.min(MOST / w, MOST / h);
    return f >= 1 ? Math.floor(f) : f;
  }
  function setup(section) {
    var g = { zoom: null, cx: null, cy: null, views: [] };
    section.querySelectorAll('.view').forEach(function (el) {
      var img = el.querySelector('img');
      if (!img || !(img.naturalWidth > 0)) return;
      var v = { el: el, pane: el.querySelector('.pane'), w: img.naturalWidth, h: img.naturalHeight };
      v.fit = fitOf(v.w, v.h);
      el.style.width = Math.round(v.w * v.fit) + 'px';
      el.style.height = Math.round(v.h * v.fit) + 'px';
      el.classList.add('ready');
      g.views.push(v);
    });
    if (!g.views.length) return;
    var first = g.views[0];
    var diffView = g.views.filter(function (v) { return v.el.querySelector('.boxes'); })[0] || first;
    function zoomOf(v) { return g.zoom === null ? v.fit : g.zoom; }
    function levels() {
      var all = LEVELS.concat([first.fit]).sort(function (a, b) { return a - b; });
      return all.filter(function (l, k) { return k === 0 || l !== all[k - 1]; });
    }
    function named(z) { return Math.round(z * 100) / 100 + '\u00d7'; }
    function apply() {
      g.views.forEach(function (v) {
        var z = zoomOf(v);
        v.pane.style.width = v.w * z + 'px';
        v.pane.style.height = v.h * z + 'px';
        v.pane.classList.toggle('enlarged', z > 1);
        var cx = g.cx === null ? v.w / 2 : g.cx, cy = g.cy === null ? v.h / 2 : g.cy;
        v.el.scrollLeft = cx * z - v.el.clientWidth / 2;
        v.el.scrollTop = cy * z - v.el.clientHeight / 2;
      });
      // The centre the first view could scroll to is the one all keep.
      var z = zoomOf(first), e = first.el;
      if (e.clientWidth > 0) {
        g.cx = first.w * z > e.clientWidth ? (e.scrollLeft + e.clientWidth / 2) / z : first.w / 2;
        g.cy = first.h * z > e.clientHeight ? (e.scrollTop + e.clientHeight / 2) / z : first.h / 2;
      }
      var key = g.zoom === null ? 'fit' : String(g.zoom);
      section.setAttribute('data-zoom', key);
      var label = section.querySelector('.zoom-level');
      if (label) label.textContent = (g.zoom === null ? 'fit, ' : '') + named(z);
      section.querySelectorAll('.zoom button').forEach(function (b) {
        b.setAttribute('aria-pressed', String(b.getAttribute('data-zoom') === key));
      });
    }
    function setZoom(z) { g.zoom = z === null || z === first.fit ? null : z; }
    section.querySelectorAll('.zoom button').forEach(function (b) {
      b.addEventListener('click', function () {
        var z = b.getAttribute('data-zoom');
        if (z === 'fit') { g.cx = g.cy = null; setZoom(null); } else setZoom(Number(z));
        apply();
      });
    });
    g.views.forEach(function (v) {
      v.el.addEventListener('wheel', function (e) {
        if (!e.ctrlKey && !e.metaKey) return;
        e.preventDefault();
        var z = zoomOf(v), ls = levels(), next;
        if (e.deltaY < 0) next = ls.filter(function (l) { return l > z * 1.0001; })[0];
        else next = ls.filter(function (l) { return l < z / 1.0001; }).pop();
        if (next === undefined) return;
        // The image pixel under the pointer stays under it.
        var p = v.pane.getBoundingClientRect(), r = v.el.getBoundingClientRect();
        var px = (e.clientX - p.left) / z, py = (e.clientY - p.top) / z;
        var mx = e.clientX - r.left - v.el.clientLeft, my = e.clientY - r.top - v.el.clientTop;
        g.cx = px + (v.el.clientWidth / 2 - mx) / next;
        g.cy = py + (v.el.clientHeight / 2 - my) / next;
        setZoom(next);
        apply();
      }, { passive: false });
      v.el.addEventListener('dragstart', function (e) { e.preventDefault(); });
      v.el.addEventListener('pointerdown', function (e) {
        if (e.button !== 0) return;
        var r = v.el.getBoundingClientRect();
        if (e.clientX > r.right - NEAR && e.clientY > r.bottom - NEAR) return; // the resize corner
        e.preventDefault();
        var z = zoomOf(v), sx = e.clientX, sy = e.clientY, cx = g.cx, cy = g.cy;
        v.el.classList.add('panning');
        function move(m) {
          g.cx = cx - (m.clientX - sx) / z;
          g.cy = cy - (m.clientY - sy) / z;
          apply();
        }
        function up() {
          window.removeEventListener('pointermove', move);
          window.removeEventListener('pointerup', up);
          window.removeEventListener('pointercancel', up);
          v.el.classList.remove('panning');
        }
        window.addEventListener('pointermove', move);
        window.addEventListener('pointerup', up);
        window.addEventListener('pointercancel', up);
      });
    });
    section.querySelectorAll('tr.region').forEach(function (row) {
      var d = row.dataset, box = section.querySelector('.boxes .box[data-region="' + d.region + '"]');
      function hot(on) { if (box) box.classList.toggle('hot', on || row.classList.contains('selected')); }
      function go() {
        var x = Number(d.x), y = Number(d.y), w = Number(d.width), h = Number(d.height);
        var vw = diffView.el.clientWidth, vh = diffView.el.clientHeight, best = null;
        levels().forEach(function (l) {
          if ((l <= NEAR || l === first.fit) && (w + 8) * l <= vw && (h + 8) * l <= vh) best = l;
        });
        setZoom(best);
        g.cx = x + w / 2;
        g.cy = y + h / 2;
        section.querySelectorAll('tr.region.selected').forEach(function (o) { o.classList.remove('selected'); });
        section.querySelectorAll('.boxes .box.hot').forEach(function (o) { o.classList.remove('hot'); });
        row.classList.add('selected');
        hot(true);
        apply();
      }
      row.addEventListener('click', go);
      row.addEventListener('keydown', function (e) {
        if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); go(); }
      });
      row.addEventListener('mouseenter', function () { hot(true); });
      row.addEventListener('mouseleave', function () { hot(false); });
    });
    var details = section.querySelector('details');
    if (details) details.addEventListener('toggle', apply);
    apply();
  }
  document.querySelectorAll('section.case').forEach(function (s) {
    var imgs = Array.prototype.slice.call(s.querySelectorAll('.view img'));
    if (!imgs.length) return;
    Promise.all(imgs.map(function (img) {
      return img.decode().catch(function () {});
    })).then(function () { setup(s); });
  });
})();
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
