//! One pass over a parsed document that checks what the types cannot: every index points at
//! something that exists, every closed enumeration holds one of its values, and every required
//! extension is one rigpose can honour.
//!
//! Each problem is reported with its JSON path (`meshes[0].primitives[1].indices`), so the
//! importer after it can index arrays freely. Checks that need the binary data (bounds,
//! strides, counts) happen where the data is read, in [`super::accessor`].

use std::path::Path;

use super::accessor::{DataType, Dimensions};
use super::document::Root;
use super::error::GltfError;
use super::extensions;

/// Checks `root`; the first problem found is the error.
pub(crate) fn validate(file: &Path, root: &Root) -> Result<(), GltfError> {
    Checker { file, root }.run()
}

struct Checker<'a> {
    file: &'a Path,
    root: &'a Root,
}

/// The top-level arrays that indices point into.
#[derive(Clone, Copy)]
enum Array {
    Accessors,
    Buffers,
    BufferViews,
    Cameras,
    Images,
    Materials,
    Meshes,
    Nodes,
    Samplers,
    Scenes,
    Skins,
    Textures,
}

impl Array {
    fn name(self) -> &'static str {
        match self {
            Array::Accessors => "accessors",
            Array::Buffers => "buffers",
            Array::BufferViews => "bufferViews",
            Array::Cameras => "cameras",
            Array::Images => "images",
            Array::Materials => "materials",
            Array::Meshes => "meshes",
            Array::Nodes => "nodes",
            Array::Samplers => "samplers",
            Array::Scenes => "scenes",
            Array::Skins => "skins",
            Array::Textures => "textures",
        }
    }
}

impl Checker<'_> {
    fn len(&self, a: Array) -> usize {
        let r = self.root;
        match a {
            Array::Accessors => r.accessors.len(),
            Array::Buffers => r.buffers.len(),
            Array::BufferViews => r.buffer_views.len(),
            Array::Cameras => r.cameras.len(),
            Array::Images => r.images.len(),
            Array::Materials => r.materials.len(),
            Array::Meshes => r.meshes.len(),
            Array::Nodes => r.nodes.len(),
            Array::Samplers => r.samplers.len(),
            Array::Scenes => r.scenes.len(),
            Array::Skins => r.skins.len(),
            Array::Textures => r.textures.len(),
        }
    }

    /// Checks that `index`, found at `path`, points into `array`.
    fn index(
        &self,
        path: impl Fn() -> String,
        array: Array,
        index: usize,
    ) -> Result<(), GltfError> {
        let len = self.len(array);
        if index < len {
            return Ok(());
        }
        Err(GltfError::at(
            self.file,
            path(),
            format!(
                "index {index} is out of range: the file has {len} {}",
                array.name()
            ),
        ))
    }

    fn opt(
        &self,
        path: impl Fn() -> String,
        array: Array,
        index: Option<usize>,
    ) -> Result<(), GltfError> {
        index.map_or(Ok(()), |i| self.index(path, array, i))
    }

    fn invalid(&self, path: String, problem: impl Into<String>) -> GltfError {
        GltfError::at(self.file, path, problem)
    }

    fn run(&self) -> Result<(), GltfError> {
        let r = self.root;
        if !r.asset.version.starts_with("2.") {
            return Err(self.invalid(
                "asset.version".into(),
                format!(
                    "glTF version {:?} is not supported (only 2.x)",
                    r.asset.version
                ),
            ));
        }
        for (i, name) in r.extensions_required.iter().enumerate() {
            if !extensions::is_supported(name) {
                return Err(self.invalid(
                    format!("extensionsRequired[{i}]"),
                    format!("{name} is required by this file and not supported"),
                ));
            }
        }
        for (i, a) in r.accessors.iter().enumerate() {
            let p = |m: &str| format!("accessors[{i}].{m}");
            if DataType::from_code(a.component_type).is_none() {
                return Err(self.invalid(
                    p("componentType"),
                    format!("{} is not a glTF component type", a.component_type),
                ));
            }
            if Dimensions::from_name(&a.kind).is_none() {
                return Err(self.invalid(
                    p("type"),
                    format!("{:?} is not a glTF accessor type", a.kind),
                ));
            }
            self.opt(|| p("bufferView"), Array::BufferViews, a.buffer_view)?;
            if let Some(s) = &a.sparse {
                self.index(
                    || p("sparse.indices.bufferView"),
                    Array::BufferViews,
                    s.indices.buffer_view,
                )?;
                self.index(
                    || p("sparse.values.bufferView"),
                    Array::BufferViews,
                    s.values.buffer_view,
                )?;
            }
        }
        for (i, a) in r.animations.iter().enumerate() {
            for (c, ch) in a.channels.iter().enumerate() {
                let p = |m: &str| format!("animations[{i}].channels[{c}].{m}");
                if ch.sampler >= a.samplers.len() {
                    return Err(self.invalid(
                        p("sampler"),
                        format!(
                            "index {} is out of range: the animation has {} samplers",
                            ch.sampler,
                            a.samplers.len()
                        ),
                    ));
                }
                self.opt(|| p("target.node"), Array::Nodes, ch.target.node)?;
            }
            for (s, sampler) in a.samplers.iter().enumerate() {
                let p = |m: &str| format!("animations[{i}].samplers[{s}].{m}");
                self.index(|| p("input"), Array::Accessors, sampler.input)?;
                self.index(|| p("output"), Array::Accessors, sampler.output)?;
                if let Some(interp) = &sampler.interpolation {
                    if !matches!(interp.as_str(), "LINEAR" | "STEP" | "CUBICSPLINE") {
                        return Err(self.invalid(
                            p("interpolation"),
                            format!("{interp:?} is not LINEAR, STEP or CUBICSPLINE"),
                        ));
                    }
                }
            }
        }
        for (i, v) in r.buffer_views.iter().enumerate() {
            self.index(
                || format!("bufferViews[{i}].buffer"),
                Array::Buffers,
                v.buffer,
            )?;
        }
        for (i, c) in r.cameras.iter().enumerate() {
            let ok = match c.kind.as_str() {
                "perspective" => c.perspective.is_some(),
                "orthographic" => c.orthographic.is_some(),
                _ => {
                    return Err(self.invalid(
                        format!("cameras[{i}].type"),
                        format!("{:?} is not perspective or orthographic", c.kind),
                    ))
                }
            };
            if !ok {
                return Err(
                    self.invalid(format!("cameras[{i}].{}", c.kind), "required value missing")
                );
            }
        }
        for (i, img) in r.images.iter().enumerate() {
            self.opt(
                || format!("images[{i}].bufferView"),
                Array::BufferViews,
                img.buffer_view,
            )?;
        }
        for (i, m) in r.materials.iter().enumerate() {
            if let Some(t) = m
                .pbr_metallic_roughness
                .as_ref()
                .and_then(|p| p.base_color_texture.as_ref())
            {
                self.index(
                    || format!("materials[{i}].pbrMetallicRoughness.baseColorTexture.index"),
                    Array::Textures,
                    t.index,
                )?;
            }
            if let Some(mode) = &m.alpha_mode {
                if !matches!(mode.as_str(), "OPAQUE" | "MASK" | "BLEND") {
                    return Err(self.invalid(
                        format!("materials[{i}].alphaMode"),
                        format!("{mode:?} is not OPAQUE, MASK or BLEND"),
                    ));
                }
            }
        }
        for (i, mesh) in r.meshes.iter().enumerate() {
            for (k, prim) in mesh.primitives.iter().enumerate() {
                let p = |m: &str| format!("meshes[{i}].primitives[{k}].{m}");
                for (name, &a) in &prim.attributes {
                    self.index(|| p(&format!("attributes.{name}")), Array::Accessors, a)?;
                }
                self.opt(|| p("indices"), Array::Accessors, prim.indices)?;
                self.opt(|| p("material"), Array::Materials, prim.material)?;
                if let Some(mode) = prim.mode.filter(|&m| m > 6) {
                    return Err(self.invalid(
                        p("mode"),
                        format!("{mode} is not a primitive mode (0 to 6)"),
                    ));
                }
                for (t, target) in prim.targets.iter().enumerate() {
                    for (name, &a) in target {
                        self.index(|| p(&format!("targets[{t}].{name}")), Array::Accessors, a)?;
                    }
                }
            }
        }
        for (i, n) in r.nodes.iter().enumerate() {
            let p = |m: &str| format!("nodes[{i}].{m}");
            self.opt(|| p("camera"), Array::Cameras, n.camera)?;
            self.opt(|| p("skin"), Array::Skins, n.skin)?;
            self.opt(|| p("mesh"), Array::Meshes, n.mesh)?;
            for (c, &child) in n.children.iter().enumerate() {
                self.index(|| p(&format!("children[{c}]")), Array::Nodes, child)?;
            }
        }
        for (i, s) in r.samplers.iter().enumerate() {
            for (name, wrap) in [("wrapS", s.wrap_s), ("wrapT", s.wrap_t)] {
                if let Some(w) = wrap.filter(|w| !matches!(w, 33071 | 33648 | 10497)) {
                    return Err(self.invalid(
                        format!("samplers[{i}].{name}"),
                        format!("{w} is not a wrap mode (33071, 33648 or 10497)"),
                    ));
                }
            }
        }
        self.opt(|| "scene".into(), Array::Scenes, r.scene)?;
        for (i, s) in r.scenes.iter().enumerate() {
            for (k, &n) in s.nodes.iter().enumerate() {
                self.index(|| format!("scenes[{i}].nodes[{k}]"), Array::Nodes, n)?;
            }
        }
        for (i, s) in r.skins.iter().enumerate() {
            let p = |m: &str| format!("skins[{i}].{m}");
            self.opt(
                || p("inverseBindMatrices"),
                Array::Accessors,
                s.inverse_bind_matrices,
            )?;
            self.opt(|| p("skeleton"), Array::Nodes, s.skeleton)?;
            for (k, &j) in s.joints.iter().enumerate() {
                self.index(|| p(&format!("joints[{k}]")), Array::Nodes, j)?;
            }
        }
        for (i, t) in r.textures.iter().enumerate() {
            self.opt(
                || format!("textures[{i}].sampler"),
                Array::Samplers,
                t.sampler,
            )?;
            self.opt(|| format!("textures[{i}].source"), Array::Images, t.source)?;
        }
        Ok(())
    }
}
