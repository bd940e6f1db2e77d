//! New animation clips written into an output: one sampler per animated property of each node,
//! its keys appended as new accessors (times with the `min`/`max` the specification requires,
//! values as VEC3 or VEC4 floats), and the clip appended to `animations`.

use super::super::error::GltfError;
use super::super::import::GltfFile;
use super::append::Appender;
use crate::model::animation::{Animation, Interpolation, Property};

/// Appends `clip` (node indices are skeleton indices of `file`'s rig) to `out`.
pub(super) fn append_clip(
    file: &GltfFile,
    clip: &Animation,
    out: &mut Appender,
) -> Result<(), GltfError> {
    let skeleton = &file.rig.skeleton;
    let bad = |problem: String| GltfError::container(&file.path, "new animation", problem);
    let mut samplers = Vec::with_capacity(clip.channels.len());
    let mut channels = Vec::with_capacity(clip.channels.len());
    // Channels keyed at the same times share one input accessor.
    let mut inputs: Vec<(&[f32], usize)> = Vec::new();
    for (k, c) in clip.channels.iter().enumerate() {
        if c.node >= skeleton.len() {
            return Err(bad(format!(
                "channel {k} drives node {} of {}",
                c.node,
                skeleton.len()
            )));
        }
        let (path, components, type_) = match c.property {
            Property::Translation => ("translation", 3, "VEC3"),
            Property::Rotation => ("rotation", 4, "VEC4"),
            Property::Scale => ("scale", 3, "VEC3"),
        };
        let per_key = match c.interpolation {
            Interpolation::CubicSpline => 3 * components,
            _ => components,
        };
        if c.times.is_empty()
            || c.values.len() != c.times.len() * per_key
            || c.times
                .windows(2)
                .any(|w| w[0].partial_cmp(&w[1]) != Some(std::cmp::Ordering::Less))
            || c.times.iter().chain(&c.values).any(|v| !v.is_finite())
        {
            return Err(bad(format!(
                "channel {k} ({path} of {:?}) needs increasing finite times and {per_key} finite values per key",
                skeleton.name(c.node)
            )));
        }
        let input = match inputs.iter().find(|(t, _)| *t == c.times.as_slice()) {
            Some(&(_, accessor)) => accessor,
            None => {
                let accessor = out.push_floats(&c.times, "SCALAR", 1, None, true);
                inputs.push((&c.times, accessor));
                accessor
            }
        };
        let output = out.push_floats(&c.values, type_, components, None, false);
        let interpolation = match c.interpolation {
            Interpolation::Step => "STEP",
            Interpolation::Linear => "LINEAR",
            Interpolation::CubicSpline => "CUBICSPLINE",
        };
        samplers.push(format!(
            "{{\"input\":{input},\"output\":{output},\"interpolation\":\"{interpolation}\"}}"
        ));
        channels.push(format!(
            "{{\"sampler\":{k},\"target\":{{\"node\":{},\"path\":\"{path}\"}}}}",
            skeleton.source_index(c.node)
        ));
    }
    let name = serde_json::to_string(&clip.name).map_err(|e| bad(e.to_string()))?;
    out.push_element(
        "animations",
        format!(
            "{{\"name\":{name},\"samplers\":[{}],\"channels\":[{}]}}",
            samplers.join(","),
            channels.join(",")
        ),
    );
    Ok(())
}
