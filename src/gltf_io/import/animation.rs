//! Animations: the channels that drive node translation, rotation and scale, with their keys.
//!
//! Channels that animate something else are not sampled: morph weights (issue 9), channels
//! whose target has no `node` (`KHR_animation_pointer` says what they animate) and paths that
//! extensions define. They stay in the file byte for byte; the loader says so once.

use super::importer::Importer;
use crate::gltf_io::accessor;
use crate::gltf_io::error::GltfError;
use crate::model::animation::{Animation, Channel, Interpolation, Property};
use crate::model::skeleton::Skeleton;

impl Importer<'_> {
    pub(super) fn animations(&mut self, skeleton: &Skeleton) -> Result<Vec<Animation>, GltfError> {
        let root = self.data.root;
        let mut animations = Vec::with_capacity(root.animations.len());
        let mut not_sampled = 0usize;
        for (a, anim) in root.animations.iter().enumerate() {
            let mut channels = Vec::new();
            for (c, ch) in anim.channels.iter().enumerate() {
                let path = format!("animations[{a}].channels[{c}]");
                let property = match ch.target.path.as_str() {
                    "translation" => Property::Translation,
                    "rotation" => Property::Rotation,
                    "scale" => Property::Scale,
                    "weights" => continue,
                    _ => {
                        not_sampled += 1;
                        continue;
                    }
                };
                let Some(node) = ch.target.node else {
                    not_sampled += 1;
                    continue;
                };
                let s = ch.sampler;
                let sampler = &anim.samplers[s];
                let interpolation = match sampler.interpolation.as_deref() {
                    Some("STEP") => Interpolation::Step,
                    Some("CUBICSPLINE") => Interpolation::CubicSpline,
                    _ => Interpolation::Linear,
                };
                let spath = |m: &str| format!("animations[{a}].samplers[{s}].{m}");
                let times = accessor::read_f32(&self.data, sampler.input)
                    .map_err(|e| e.used_by(|| spath("input")))?;
                let values = accessor::read_f32(&self.data, sampler.output)
                    .map_err(|e| e.used_by(|| spath("output")))?;
                let width = if property == Property::Rotation { 4 } else { 3 };
                let per_key = if interpolation == Interpolation::CubicSpline {
                    3 * width
                } else {
                    width
                };
                if times.is_empty() {
                    self.warn(&path, "the sampler has no keys; channel ignored");
                    continue;
                }
                if times.windows(2).any(|w| w[1] <= w[0]) {
                    self.warn(
                        &path,
                        "key times are not strictly increasing; channel ignored",
                    );
                    continue;
                }
                let expected = times.len().saturating_mul(per_key);
                if values.len() != expected {
                    return Err(self.err(
                        spath("output"),
                        format!(
                            "{} floats for {} keys, expected {expected}",
                            values.len(),
                            times.len(),
                        ),
                    ));
                }
                channels.push(Channel {
                    node: skeleton.from_source(node),
                    property,
                    interpolation,
                    times,
                    values,
                });
            }
            animations.push(Animation {
                name: anim.name.clone().unwrap_or_default(),
                channels,
            });
        }
        if not_sampled > 0 {
            self.warn(
                "animations",
                format!("{not_sampled} channel(s) animate something other than a node's translation, rotation or scale (KHR_animation_pointer or an extension's path); they are kept in written files and not sampled"),
            );
        }
        Ok(animations)
    }
}
