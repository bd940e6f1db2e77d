//! `rigpose inspect FILE.bvh`: a BVH take's joints (name, parent, offset, channel order), its
//! frame count, frame time and duration, and the world positions of one frame.

use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

use super::CliError;

/// Describes `path` at `frame` (default 0), as text or JSON.
pub fn run(
    path: &Path,
    frame: Option<usize>,
    json: bool,
    has_edits: bool,
) -> Result<ExitCode, CliError> {
    if has_edits {
        return Err(format!(
            "{}: pose edits apply to glTF models; a BVH take is reported as it is (choose a frame with --frame)",
            path.display()
        )
        .into());
    }
    let take = super::motion::read_bvh(path)?;
    let frame = frame.unwrap_or(0);
    let summary = take
        .summary(frame)
        .map_err(|e| format!("{}: --frame {frame}: {e}", path.display()))?;
    if json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(ExitCode::SUCCESS);
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: BVH, {} joints, {} end sites, {} frames at {:.6} s ({:.2} fps), {:.3} s",
        path.display(),
        summary.joints.len(),
        summary.end_sites.len(),
        summary.frames,
        summary.frame_time,
        1.0 / summary.frame_time,
        summary.duration
    );
    let _ = writeln!(
        s,
        "world positions at frame {} (file units and axes):",
        summary.frame
    );
    // Depth for indentation: parents come before children in a BVH.
    let mut depth: Vec<usize> = Vec::with_capacity(summary.joints.len());
    for j in &summary.joints {
        let d = j
            .parent
            .as_ref()
            .and_then(|p| summary.joints.iter().position(|x| &x.name == p))
            .map_or(0, |p| depth[p] + 1);
        depth.push(d);
        let channels: Vec<&str> = j.channels.iter().map(|c| c.name()).collect();
        let _ = writeln!(
            s,
            "{:indent$}{}  offset [{:.4}, {:.4}, {:.4}]  channels {}  at [{:.4}, {:.4}, {:.4}]",
            "",
            j.name,
            j.offset[0],
            j.offset[1],
            j.offset[2],
            channels.join(" "),
            j.world_position[0],
            j.world_position[1],
            j.world_position[2],
            indent = 2 * d.min(64)
        );
    }
    out!("{s}");
    Ok(ExitCode::SUCCESS)
}
