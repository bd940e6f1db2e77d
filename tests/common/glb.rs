//! A GLB taken apart and put back together, for tests that plant changes in real files: edit
//! the JSON (`serde_json::Value`) and the BIN chunk, then write a valid GLB again.

use serde_json::Value;

/// A GLB's JSON and BIN chunks.
pub struct Glb {
    /// The JSON chunk, parsed.
    pub json: Value,
    /// The BIN chunk (empty when there is none).
    pub bin: Vec<u8>,
}

impl Glb {
    /// Reads a GLB file.
    pub fn read(path: &std::path::Path) -> Glb {
        let b = std::fs::read(path).unwrap();
        assert_eq!(&b[..4], b"glTF", "{}", path.display());
        let u32_at = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().unwrap()) as usize;
        let json_len = u32_at(12);
        let json = serde_json::from_slice(&b[20..20 + json_len]).unwrap();
        let rest = 20 + json_len;
        let bin = if rest + 8 <= b.len() {
            let len = u32_at(rest);
            b[rest + 8..rest + 8 + len].to_vec()
        } else {
            Vec::new()
        };
        Glb { json, bin }
    }

    /// Writes the GLB (chunks padded to 4 bytes, the JSON with spaces, BIN with zeros).
    pub fn write(&self, path: &std::path::Path) {
        std::fs::write(path, self.bytes()).unwrap();
    }

    /// The GLB's bytes, as [`Glb::write`] writes them.
    pub fn bytes(&self) -> Vec<u8> {
        let mut json = serde_json::to_vec(&self.json).unwrap();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let mut bin = self.bin.clone();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        if !bin.is_empty() {
            out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
            out.extend_from_slice(b"BIN\0");
            out.extend_from_slice(&bin);
        }
        out
    }

    /// The byte offset in BIN of element `index` of accessor `accessor` (tightly packed or
    /// with the view's stride), and its element size in bytes.
    pub fn element(&self, accessor: usize, index: usize) -> (usize, usize) {
        let a = &self.json["accessors"][accessor];
        let view = &self.json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
        let comps = match a["type"].as_str().unwrap() {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            "MAT4" => 16,
            t => panic!("accessor type {t}"),
        };
        let size = match a["componentType"].as_u64().unwrap() {
            5120 | 5121 => 1,
            5122 | 5123 => 2,
            _ => 4,
        } * comps;
        let stride = view["byteStride"].as_u64().map_or(size, |s| s as usize);
        let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
            + a["byteOffset"].as_u64().unwrap_or(0) as usize;
        (start + index * stride, size)
    }

    /// Element `index` of a float accessor.
    pub fn floats(&self, accessor: usize, index: usize) -> Vec<f32> {
        let (at, size) = self.element(accessor, index);
        self.bin[at..at + size]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    /// Replaces element `index` of a float accessor.
    pub fn set_floats(&mut self, accessor: usize, index: usize, values: &[f32]) {
        let (at, size) = self.element(accessor, index);
        assert_eq!(values.len() * 4, size);
        for (k, v) in values.iter().enumerate() {
            self.bin[at + 4 * k..at + 4 * k + 4].copy_from_slice(&v.to_le_bytes());
        }
    }

    /// The index of the node called `name`.
    pub fn node(&self, name: &str) -> usize {
        self.json["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .position(|n| n["name"] == name)
            .unwrap_or_else(|| panic!("no node {name}"))
    }
}
