//! Turns a glTF file into a [`Rig`]: the only place that knows about gltf's types.
//!
//! Everything is checked here, once: JSON syntax (with line and column), the document's own
//! validity (index ranges, enum values, with a JSON path), buffer and accessor bounds, attribute
//! types and counts, index ranges, joint indices against every skin that uses a mesh, finite
//! numbers. What survives is a rig the runtime can use without further checks.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{Affine3A, Mat4, Quat, Vec2, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::json::validation::Validate as _;
use gltf::mesh::Mode;
use gltf::Document;

use super::accessor::{self, Buffers};
use super::container::Container;
use super::error::{GltfError, Location};
use crate::model::animation::{Animation, Channel, Interpolation, Property};
use crate::model::mesh::{
    AlphaMode, ImageData, ImageSource, InfluenceSet, Influences, Material, Mesh, Primitive,
    TextureRef, Topology, Wrap,
};
use crate::model::rig::{CameraInfo, CameraProjection, MeshInstance, Rig};
use crate::model::skeleton::{RawNode, Skeleton};
use crate::model::skin::Skin;
use crate::model::transform::Trs;

/// Extensions that change how geometry is stored; rigpose cannot decode them.
const UNDECODABLE_EXTENSIONS: &[&str] = &["KHR_draco_mesh_compression", "EXT_meshopt_compression"];

/// Weight sums further than this from 1 are reported (they are renormalised either way).
const WEIGHT_SUM_TOLERANCE: f32 = 1e-3;

/// A glTF file loaded for posing: the rig plus what a lossless writer needs.
#[derive(Debug)]
pub struct GltfFile {
    /// The path it was read from.
    pub path: PathBuf,
    /// The original bytes.
    pub container: Container,
    /// The rig built from it.
    pub rig: Rig,
    /// Problems that did not stop loading (one line each, file name included).
    pub warnings: Vec<String>,
    /// The validated document, kept for the writer (resource URIs).
    pub(crate) document: Document,
}

/// Reads and validates `path`.
pub fn load(path: &Path) -> Result<GltfFile, GltfError> {
    let bytes = std::fs::read(path).map_err(|e| GltfError::io(path, "cannot read", e))?;
    load_bytes(path, bytes)
}

/// Loads a file whose bytes are already in memory; `path` names it in messages and resolves
/// relative URIs.
pub fn load_bytes(path: &Path, bytes: Vec<u8>) -> Result<GltfFile, GltfError> {
    let container = Container::parse(path, bytes)?;
    let document = parse_document(path, container.json_bytes())?;
    let buffers = resolve_buffers(path, &document, container.bin_bytes())?;
    let mut warnings = Vec::new();
    let rig = Importer {
        file: path,
        doc: &document,
        buffers: &buffers,
        warnings: &mut warnings,
    }
    .import()?;
    Ok(GltfFile {
        path: path.to_path_buf(),
        container,
        rig,
        warnings,
        document,
    })
}

/// Parses and validates the JSON; returns the document and its typed view.
pub(crate) fn parse_document(file: &Path, json: &[u8]) -> Result<Document, GltfError> {
    let root: gltf::json::Root = serde_json::from_slice(json).map_err(|e| GltfError::Invalid {
        file: file.to_path_buf(),
        location: Location::Text {
            line: e.line(),
            column: e.column(),
        },
        problem: format!("invalid glTF JSON: {}", without_position(&e)),
    })?;
    if !root.asset.version.starts_with("2.") {
        return Err(GltfError::at(
            file,
            "asset.version",
            format!(
                "glTF version {:?} is not supported (only 2.x)",
                root.asset.version
            ),
        ));
    }
    let mut errors = Vec::new();
    root.validate(&root, gltf::json::Path::new, &mut |path, error| {
        errors.push((path().to_string(), error))
    });
    for (path, error) in errors {
        if path.starts_with("extensionsRequired") {
            // The gltf crate rejects extensions it has no types for; most (materials, lights)
            // do not affect skinning. Only geometry compression stops us.
            let index: usize = path
                .trim_start_matches("extensionsRequired[")
                .trim_end_matches(']')
                .parse()
                .unwrap_or(usize::MAX);
            let name = root
                .extensions_required
                .get(index)
                .map(String::as_str)
                .unwrap_or("");
            if UNDECODABLE_EXTENSIONS.contains(&name) {
                return Err(GltfError::at(
                    file,
                    path,
                    format!("the file requires {name}, which rigpose cannot decode; export without compression"),
                ));
            }
            continue;
        }
        return Err(GltfError::at(file, path, describe(error)));
    }
    Ok(Document::from_json_without_validation(root))
}

/// serde_json's message without its trailing " at line L column C" (the location says it).
pub(crate) fn without_position(e: &serde_json::Error) -> String {
    let text = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    text.strip_suffix(&suffix).unwrap_or(&text).to_string()
}

fn describe(error: gltf::json::validation::Error) -> &'static str {
    use gltf::json::validation::Error as E;
    match error {
        E::IndexOutOfBounds => "index out of range",
        E::Invalid => "invalid value",
        E::Missing => "required value missing",
        E::Oversize => "size or offset too large",
        E::Unsupported => "unsupported",
    }
}

fn resolve_buffers<'a>(
    file: &Path,
    doc: &Document,
    bin: Option<&'a [u8]>,
) -> Result<Buffers<'a>, GltfError> {
    let mut data = Vec::new();
    for buffer in doc.buffers() {
        let path = format!("buffers[{}]", buffer.index());
        let bytes: Cow<'a, [u8]> = match buffer.source() {
            gltf::buffer::Source::Bin => match bin {
                Some(bin) if buffer.index() == 0 => Cow::Borrowed(bin),
                _ => {
                    return Err(GltfError::at(
                        file,
                        path,
                        "the buffer has no uri and there is no GLB BIN chunk for it",
                    ))
                }
            },
            gltf::buffer::Source::Uri(uri) => {
                Cow::Owned(read_uri(file, &format!("{path}.uri"), uri)?)
            }
        };
        if bytes.len() < buffer.length() {
            return Err(GltfError::at(
                file,
                format!("{path}.byteLength"),
                format!(
                    "the buffer declares {} bytes but its data has only {}",
                    buffer.length(),
                    bytes.len()
                ),
            ));
        }
        data.push(bytes);
    }
    Ok(Buffers { data })
}

/// Decodes a data URI or reads a file relative to `file`'s folder.
pub(crate) fn read_uri(file: &Path, path: &str, uri: &str) -> Result<Vec<u8>, GltfError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let Some((header, payload)) = rest.split_once(',') else {
            return Err(GltfError::at(file, path, "malformed data URI: no ','"));
        };
        if !header.ends_with(";base64") {
            return Err(GltfError::at(
                file,
                path,
                "only base64 data URIs are supported",
            ));
        }
        return base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| GltfError::at(file, path, format!("malformed base64 in data URI: {e}")));
    }
    let target = resolve_relative(file, uri);
    std::fs::read(&target).map_err(|e| {
        GltfError::at(
            file,
            path,
            format!("cannot read referenced file {}: {e}", target.display()),
        )
    })
}

/// The path a relative URI names, resolved against `file`'s folder (with %XX decoded).
pub(crate) fn resolve_relative(file: &Path, uri: &str) -> PathBuf {
    let dir = file.parent().unwrap_or(Path::new(""));
    dir.join(percent_decode(uri))
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Ok(v) = u8::from_str_radix(&s[i + 1..i + 3], 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

struct Importer<'a, 'b> {
    file: &'a Path,
    doc: &'a Document,
    buffers: &'a Buffers<'b>,
    warnings: &'a mut Vec<String>,
}

impl Importer<'_, '_> {
    fn err(&self, path: impl Into<String>, problem: impl Into<String>) -> GltfError {
        GltfError::at(self.file, path, problem)
    }

    fn warn(&mut self, path: &str, problem: impl std::fmt::Display) {
        self.warnings
            .push(format!("{}: {path}: {problem}", self.file.display()));
    }

    fn floats(&self, index: usize) -> Result<Vec<f32>, GltfError> {
        accessor::read_f32(self.file, self.doc, self.buffers, index)
    }

    fn import(mut self) -> Result<Rig, GltfError> {
        let skeleton = self.skeleton()?;
        let skins = self.skins(&skeleton)?;
        let materials = self.materials();
        let images = self.images()?;
        let meshes = self.meshes()?;
        let instances = self.instances(&skeleton, &skins, &meshes)?;
        let animations = self.animations(&skeleton)?;
        let cameras = self.cameras(&skeleton);
        Ok(Rig {
            skeleton,
            skins,
            meshes,
            instances,
            materials,
            images,
            animations,
            cameras,
        })
    }

    fn cameras(&self, skeleton: &Skeleton) -> Vec<CameraInfo> {
        self.doc
            .cameras()
            .map(|camera| CameraInfo {
                name: camera.name().unwrap_or("").to_string(),
                node: self
                    .doc
                    .nodes()
                    .find(|n| n.camera().is_some_and(|c| c.index() == camera.index()))
                    .map(|n| skeleton.from_source(n.index())),
                projection: match camera.projection() {
                    gltf::camera::Projection::Perspective(p) => CameraProjection::Perspective {
                        yfov: p.yfov(),
                        aspect_ratio: p.aspect_ratio(),
                        znear: p.znear(),
                        zfar: p.zfar(),
                    },
                    gltf::camera::Projection::Orthographic(o) => CameraProjection::Orthographic {
                        xmag: o.xmag(),
                        ymag: o.ymag(),
                        znear: o.znear(),
                        zfar: o.zfar(),
                    },
                },
            })
            .collect()
    }

    fn skeleton(&self) -> Result<Skeleton, GltfError> {
        let mut raw = Vec::with_capacity(self.doc.nodes().len());
        for node in self.doc.nodes() {
            let path = format!("nodes[{}]", node.index());
            let rest = match node.transform() {
                gltf::scene::Transform::Matrix { matrix } => {
                    let m = Mat4::from_cols_array_2d(&matrix);
                    if !m.is_finite() {
                        return Err(self.err(format!("{path}.matrix"), "non-finite value"));
                    }
                    Trs::from_affine(&Affine3A::from_mat4(m))
                }
                gltf::scene::Transform::Decomposed {
                    translation,
                    rotation,
                    scale,
                } => {
                    let t = Vec3::from(translation);
                    let q = Quat::from_array(rotation);
                    let s = Vec3::from(scale);
                    if !(t.is_finite() && q.is_finite() && s.is_finite()) {
                        return Err(
                            self.err(path, "non-finite value in translation, rotation or scale")
                        );
                    }
                    if q.length_squared() < 1e-12 {
                        return Err(self.err(format!("{path}.rotation"), "zero-length quaternion"));
                    }
                    Trs {
                        translation: t,
                        rotation: q.normalize(),
                        scale: s,
                    }
                }
            };
            raw.push(RawNode {
                name: node.name().unwrap_or("").to_string(),
                children: node.children().map(|c| c.index()).collect(),
                rest,
            });
        }
        Skeleton::build(&raw).map_err(|e| {
            let text = e.to_string();
            let (path, problem) = text.split_once(": ").unwrap_or(("nodes", &text));
            self.err(path, problem)
        })
    }

    fn skins(&mut self, skeleton: &Skeleton) -> Result<Vec<Skin>, GltfError> {
        let mut skins = Vec::new();
        for skin in self.doc.skins() {
            let path = format!("skins[{}]", skin.index());
            let joints: Vec<usize> = skin
                .joints()
                .map(|j| skeleton.from_source(j.index()))
                .collect();
            if joints.is_empty() {
                return Err(self.err(format!("{path}.joints"), "the skin has no joints"));
            }
            let mut seen = std::collections::HashSet::new();
            for (k, j) in skin.joints().enumerate() {
                if !seen.insert(j.index()) {
                    return Err(self.err(
                        format!("{path}.joints[{k}]"),
                        format!("node {} is listed twice", j.index()),
                    ));
                }
            }
            let inverse_bind = match skin.inverse_bind_matrices() {
                None => vec![Affine3A::IDENTITY; joints.len()],
                Some(acc) => self.inverse_binds(&path, acc.index(), joints.len())?,
            };
            let root = match skin.skeleton() {
                Some(node) => {
                    let r = skeleton.from_source(node.index());
                    if !joints.iter().all(|&j| skeleton.is_ancestor_or_self(r, j)) {
                        self.warn(
                            &format!("{path}.skeleton"),
                            format!(
                                "node {} is not a common root of the joints; using it anyway",
                                node.index()
                            ),
                        );
                    }
                    Some(r)
                }
                None => {
                    let lca = skeleton.common_ancestor(&joints);
                    if lca.is_none() {
                        self.warn(&path, "the joints do not share a common root (the specification requires one)");
                    }
                    lca
                }
            };
            skins.push(Skin {
                name: skin.name().unwrap_or("").to_string(),
                joints,
                inverse_bind,
                root,
            });
        }
        Ok(skins)
    }

    fn inverse_binds(
        &self,
        path: &str,
        index: usize,
        joints: usize,
    ) -> Result<Vec<Affine3A>, GltfError> {
        let acc = self.doc.accessors().nth(index).expect("validated index");
        if acc.dimensions() != Dimensions::Mat4 || acc.data_type() != DataType::F32 {
            return Err(self.err(
                format!("accessors[{index}]"),
                "inverse bind matrices must be MAT4 of FLOAT",
            ));
        }
        if acc.count() < joints {
            return Err(self.err(
                format!("{path}.inverseBindMatrices"),
                format!(
                    "accessor {index} has {} matrices for {joints} joints",
                    acc.count()
                ),
            ));
        }
        let data = self.floats(index)?;
        data.chunks_exact(16)
            .take(joints)
            .enumerate()
            .map(|(k, c)| {
                let m = Mat4::from_cols_slice(c);
                let row = m.row(3);
                if (row - Vec4::W).abs().max_element() > 1e-5 {
                    return Err(self.err(
                        format!("accessors[{index}]"),
                        format!(
                            "matrix {k} is not affine: last row is {row}, expected (0, 0, 0, 1)"
                        ),
                    ));
                }
                Ok(Affine3A::from_mat4(m))
            })
            .collect()
    }

    fn materials(&self) -> Vec<Material> {
        self.doc
            .materials()
            .map(|m| {
                let pbr = m.pbr_metallic_roughness();
                let base_color_texture = pbr.base_color_texture().map(|info| {
                    let tex = info.texture();
                    let sampler = tex.sampler();
                    TextureRef {
                        image: tex.source().index(),
                        tex_coord: info.tex_coord(),
                        wrap_s: wrap(sampler.wrap_s()),
                        wrap_t: wrap(sampler.wrap_t()),
                    }
                });
                Material {
                    name: m.name().unwrap_or("").to_string(),
                    base_color: Vec4::from(pbr.base_color_factor()),
                    base_color_texture,
                    alpha_mode: match m.alpha_mode() {
                        gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                        gltf::material::AlphaMode::Mask => {
                            AlphaMode::Mask(m.alpha_cutoff().unwrap_or(0.5))
                        }
                        gltf::material::AlphaMode::Blend => AlphaMode::Blend,
                    },
                    double_sided: m.double_sided(),
                }
            })
            .collect()
    }

    fn images(&mut self) -> Result<Vec<ImageData>, GltfError> {
        let mut images = Vec::new();
        for image in self.doc.images() {
            let path = format!("images[{}]", image.index());
            let (source, mime) = match image.source() {
                gltf::image::Source::View { view, mime_type } => {
                    let data = &self.buffers.data[view.buffer().index()];
                    let range = view.offset()..view.offset().saturating_add(view.length());
                    let Some(bytes) = data.get(range) else {
                        return Err(self.err(
                            format!("bufferViews[{}]", view.index()),
                            "the buffer view lies outside its buffer",
                        ));
                    };
                    (
                        ImageSource::Embedded(bytes.to_vec()),
                        Some(mime_type.to_string()),
                    )
                }
                gltf::image::Source::Uri { uri, mime_type } => {
                    let source = if uri.starts_with("data:") {
                        ImageSource::Embedded(read_uri(self.file, &format!("{path}.uri"), uri)?)
                    } else {
                        ImageSource::File(resolve_relative(self.file, uri))
                    };
                    (source, mime_type.map(str::to_string))
                }
            };
            images.push(ImageData {
                mime_type: mime,
                source,
            });
        }
        Ok(images)
    }

    fn meshes(&mut self) -> Result<Vec<Mesh>, GltfError> {
        let mut meshes = Vec::new();
        for mesh in self.doc.meshes() {
            let mut primitives = Vec::new();
            for prim in mesh.primitives() {
                let path = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
                primitives.push(self.primitive(&path, &prim)?);
            }
            meshes.push(Mesh {
                name: mesh.name().unwrap_or("").to_string(),
                primitives,
            });
        }
        Ok(meshes)
    }

    /// Reads attribute `semantic` after checking its accessor type and vertex count.
    fn attribute(
        &self,
        path: &str,
        prim: &gltf::Primitive,
        semantic: &gltf::Semantic,
        dims: &[Dimensions],
        vertices: Option<usize>,
    ) -> Result<Option<(Vec<f32>, usize)>, GltfError> {
        let Some(acc) = prim.get(semantic) else {
            return Ok(None);
        };
        let apath = || format!("{path}.attributes.{}", semantic.to_string());
        if !dims.contains(&acc.dimensions()) {
            return Err(self.err(
                apath(),
                format!(
                    "accessor {} is {:?}, expected one of {dims:?}",
                    acc.index(),
                    acc.dimensions()
                ),
            ));
        }
        if let Some(n) = vertices {
            if acc.count() != n {
                return Err(self.err(
                    apath(),
                    format!(
                        "accessor {} has {} elements but POSITION has {n}",
                        acc.index(),
                        acc.count()
                    ),
                ));
            }
        }
        let width = accessor::component_count(acc.dimensions());
        Ok(Some((self.floats(acc.index())?, width)))
    }

    fn primitive(&mut self, path: &str, prim: &gltf::Primitive) -> Result<Primitive, GltfError> {
        use gltf::Semantic as S;
        let positions: Vec<Vec3> =
            match self.attribute(path, prim, &S::Positions, &[Dimensions::Vec3], None)? {
                Some((p, _)) => p.chunks_exact(3).map(Vec3::from_slice).collect(),
                None => {
                    self.warn(path, "no POSITION attribute; the primitive is skipped");
                    Vec::new()
                }
            };
        let n = Some(positions.len());
        let vec3s = |v: Vec<f32>| v.chunks_exact(3).map(Vec3::from_slice).collect::<Vec<_>>();
        let normals = self
            .attribute(path, prim, &S::Normals, &[Dimensions::Vec3], n)?
            .map(|(v, _)| {
                vec3s(v)
                    .into_iter()
                    .map(|n| n.normalize_or_zero())
                    .collect()
            });
        let tangents = self
            .attribute(path, prim, &S::Tangents, &[Dimensions::Vec4], n)?
            .map(|(v, _)| v.chunks_exact(4).map(Vec4::from_slice).collect());
        let uv0 = self
            .attribute(path, prim, &S::TexCoords(0), &[Dimensions::Vec2], n)?
            .map(|(v, _)| v.chunks_exact(2).map(Vec2::from_slice).collect());
        let colors = self
            .attribute(
                path,
                prim,
                &S::Colors(0),
                &[Dimensions::Vec3, Dimensions::Vec4],
                n,
            )?
            .map(|(v, w)| {
                v.chunks_exact(w)
                    .map(|c| Vec4::new(c[0], c[1], c[2], if w == 4 { c[3] } else { 1.0 }))
                    .collect()
            });
        let influences = self.influences(path, prim, positions.len())?;
        let (triangles, topology) = self.triangles(path, prim, positions.len())?;
        Ok(Primitive {
            positions,
            normals,
            tangents,
            uv0,
            colors,
            influences,
            triangles,
            topology,
            material: prim.material().index(),
        })
    }

    fn influences(
        &mut self,
        path: &str,
        prim: &gltf::Primitive,
        n: usize,
    ) -> Result<Option<Influences>, GltfError> {
        use gltf::Semantic as S;
        let mut sets = Vec::new();
        for set in 0u32.. {
            let (joints, weights) = (prim.get(&S::Joints(set)), prim.get(&S::Weights(set)));
            match (joints, weights) {
                (None, None) => break,
                (Some(_), None) | (None, Some(_)) => {
                    return Err(self.err(
                        format!("{path}.attributes"),
                        format!("JOINTS_{set} and WEIGHTS_{set} must come in pairs"),
                    ))
                }
                (Some(j), Some(_)) => {
                    let jpath = format!("{path}.attributes.JOINTS_{set}");
                    if j.dimensions() != Dimensions::Vec4
                        || !matches!(j.data_type(), DataType::U8 | DataType::U16)
                    {
                        return Err(self.err(
                            jpath,
                            "JOINTS must be VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT",
                        ));
                    }
                    if j.count() != n {
                        return Err(self.err(
                            jpath,
                            format!("{} elements but POSITION has {n}", j.count()),
                        ));
                    }
                    let jv = accessor::read_u32(self.file, self.doc, self.buffers, j.index())?;
                    let (wv, _) = self
                        .attribute(path, prim, &S::Weights(set), &[Dimensions::Vec4], Some(n))?
                        .expect("present");
                    sets.push(InfluenceSet {
                        joints: jv
                            .chunks_exact(4)
                            .map(|c| [c[0] as u16, c[1] as u16, c[2] as u16, c[3] as u16])
                            .collect(),
                        weights: wv
                            .chunks_exact(4)
                            .map(|c| [c[0], c[1], c[2], c[3]])
                            .collect(),
                    });
                }
            }
        }
        if sets.is_empty() {
            return Ok(None);
        }
        let mut infl = Influences {
            sets,
            unweighted: Vec::new(),
        };
        self.normalise_weights(path, &mut infl, n);
        Ok(Some(infl))
    }

    /// Makes every vertex's weights non-negative and sum to 1; warns once per primitive.
    fn normalise_weights(&mut self, path: &str, infl: &mut Influences, n: usize) {
        let (mut off, mut negative, mut worst) = (0usize, 0usize, 0f32);
        for v in 0..n {
            let mut sum = 0.0;
            for set in &mut infl.sets {
                for w in &mut set.weights[v] {
                    if *w < 0.0 {
                        negative += 1;
                        *w = 0.0;
                    }
                    sum += *w;
                }
            }
            if sum == 0.0 {
                infl.unweighted.push(v as u32);
                continue;
            }
            let deviation = (sum - 1.0).abs();
            if deviation > WEIGHT_SUM_TOLERANCE {
                off += 1;
                worst = worst.max(deviation);
            }
            if sum != 1.0 {
                for set in &mut infl.sets {
                    for w in &mut set.weights[v] {
                        *w /= sum;
                    }
                }
            }
        }
        if off > 0 || negative > 0 {
            self.warn(
                path,
                format!("{off} of {n} vertices have weights not summing to 1 (worst off by {worst:.3}){}; renormalised",
                    if negative > 0 { format!(", {negative} negative weights set to 0") } else { String::new() }),
            );
        }
        if !infl.unweighted.is_empty() {
            let count = infl.unweighted.len();
            self.warn(
                path,
                format!("{count} vertices have no joint weights; they keep their bind position"),
            );
        }
    }

    fn triangles(
        &self,
        path: &str,
        prim: &gltf::Primitive,
        n: usize,
    ) -> Result<(Vec<[u32; 3]>, Topology), GltfError> {
        let indices: Vec<u32> = match prim.indices() {
            Some(acc) => {
                let ipath = format!("{path}.indices");
                if acc.dimensions() != Dimensions::Scalar {
                    return Err(self.err(ipath, "indices must be SCALAR"));
                }
                let idx = accessor::read_u32(self.file, self.doc, self.buffers, acc.index())?;
                if let Some((k, &bad)) = idx.iter().enumerate().find(|(_, &i)| i as usize >= n) {
                    return Err(self.err(
                        format!("accessors[{}]", acc.index()),
                        format!("index {bad} at position {k} is out of range: the primitive has {n} vertices"),
                    ));
                }
                idx
            }
            None => (0..n as u32).collect(),
        };
        let tris = match prim.mode() {
            Mode::Triangles => indices
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
            // glTF 2.0, section 3.7.2.1: strips alternate winding, fans share vertex 0.
            Mode::TriangleStrip => (0..indices.len().saturating_sub(2))
                .map(|i| {
                    if i % 2 == 0 {
                        [indices[i], indices[i + 1], indices[i + 2]]
                    } else {
                        [indices[i + 1], indices[i], indices[i + 2]]
                    }
                })
                .collect(),
            Mode::TriangleFan => (1..indices.len().saturating_sub(1))
                .map(|i| [indices[i], indices[i + 1], indices[0]])
                .collect(),
            _ => return Ok((Vec::new(), Topology::PointsOrLines)),
        };
        Ok((tris, Topology::Triangles))
    }

    fn instances(
        &mut self,
        skeleton: &Skeleton,
        skins: &[Skin],
        meshes: &[Mesh],
    ) -> Result<Vec<MeshInstance>, GltfError> {
        let mut instances = Vec::new();
        for node in self.doc.nodes() {
            let Some(mesh) = node.mesh() else { continue };
            let mut skin = node.skin().map(|s| s.index());
            let m = &meshes[mesh.index()];
            if let Some(s) = skin {
                if m.primitives.iter().all(|p| p.influences.is_none()) {
                    self.warn(
                        &format!("nodes[{}].skin", node.index()),
                        format!(
                            "mesh {} has no JOINTS/WEIGHTS; it is drawn unskinned",
                            mesh.index()
                        ),
                    );
                    skin = None;
                } else {
                    let joints = skins[s].joints.len();
                    for (p, prim) in m.primitives.iter().enumerate() {
                        let Some(infl) = &prim.influences else {
                            continue;
                        };
                        if let Some(max) = infl.max_joint().filter(|&j| j as usize >= joints) {
                            return Err(self.err(
                                format!("meshes[{}].primitives[{p}].attributes.JOINTS_0", mesh.index()),
                                format!("joint index {max} is out of range for skin {s} used by node {}, which has {joints} joints", node.index()),
                            ));
                        }
                    }
                }
            }
            instances.push(MeshInstance {
                node: skeleton.from_source(node.index()),
                mesh: mesh.index(),
                skin,
            });
        }
        instances.sort_by_key(|i| i.node);
        Ok(instances)
    }

    fn animations(&mut self, skeleton: &Skeleton) -> Result<Vec<Animation>, GltfError> {
        let mut animations = Vec::new();
        for anim in self.doc.animations() {
            let mut channels = Vec::new();
            for ch in anim.channels() {
                let path = format!("animations[{}].channels[{}]", anim.index(), ch.index());
                let property = match ch.target().property() {
                    gltf::animation::Property::Translation => Property::Translation,
                    gltf::animation::Property::Rotation => Property::Rotation,
                    gltf::animation::Property::Scale => Property::Scale,
                    gltf::animation::Property::MorphTargetWeights => continue,
                };
                let sampler = ch.sampler();
                let interpolation = match sampler.interpolation() {
                    gltf::animation::Interpolation::Step => Interpolation::Step,
                    gltf::animation::Interpolation::Linear => Interpolation::Linear,
                    gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
                };
                let times = self.floats(sampler.input().index())?;
                let values = self.floats(sampler.output().index())?;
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
                if values.len() != times.len() * per_key {
                    return Err(self.err(
                        format!(
                            "animations[{}].samplers[{}].output",
                            anim.index(),
                            sampler.index()
                        ),
                        format!(
                            "{} floats for {} keys, expected {}",
                            values.len(),
                            times.len(),
                            times.len() * per_key
                        ),
                    ));
                }
                channels.push(Channel {
                    node: skeleton.from_source(ch.target().node().index()),
                    property,
                    interpolation,
                    times,
                    values,
                });
            }
            animations.push(Animation {
                name: anim.name().unwrap_or("").to_string(),
                channels,
            });
        }
        Ok(animations)
    }
}

fn wrap(mode: gltf::texture::WrappingMode) -> Wrap {
    match mode {
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_escapes_in_uris_are_decoded() {
        assert_eq!(percent_decode("my%20model.bin"), "my model.bin");
        assert_eq!(percent_decode("100%"), "100%");
        assert_eq!(percent_decode("a%zzb"), "a%zzb");
    }
}
