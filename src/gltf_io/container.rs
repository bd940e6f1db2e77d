//! The two glTF containers: a `.gltf` JSON text, or a binary `.glb` with a JSON chunk and an
//! optional BIN chunk.
//!
//! The container is told apart by its first bytes, not by the file name, and the original bytes
//! are kept so a writer can reproduce everything it does not change.

use std::ops::Range;
use std::path::Path;

use super::error::GltfError;

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;
const HEADER_LEN: usize = 12;
const CHUNK_HEADER_LEN: usize = 8;

/// Which container a file uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContainerKind {
    /// JSON text (`.gltf`).
    Json,
    /// Binary glTF (`.glb`).
    Glb,
}

/// The raw bytes of a glTF file split into its JSON and binary parts.
#[derive(Debug, Clone)]
pub struct Container {
    /// Which container the file uses.
    pub kind: ContainerKind,
    /// The whole file as read.
    pub bytes: Vec<u8>,
    /// Where the JSON text lies in `bytes` (without GLB padding).
    pub json: Range<usize>,
    /// Where the GLB BIN chunk's data lies in `bytes`, if there is one.
    pub bin: Option<Range<usize>>,
}

impl Container {
    /// The JSON text.
    pub fn json_bytes(&self) -> &[u8] {
        &self.bytes[self.json.clone()]
    }

    /// The GLB BIN chunk, if any.
    pub fn bin_bytes(&self) -> Option<&[u8]> {
        self.bin.clone().map(|r| &self.bytes[r])
    }

    /// Splits `bytes` (read from `file`) into JSON and BIN parts.
    pub fn parse(file: &Path, bytes: Vec<u8>) -> Result<Container, GltfError> {
        if bytes.starts_with(GLB_MAGIC) {
            return parse_glb(file, bytes);
        }
        let first = bytes.iter().position(|b| !b.is_ascii_whitespace());
        let json_start = match first {
            // A UTF-8 byte-order mark is tolerated in front of JSON.
            _ if bytes.starts_with(&[0xEF, 0xBB, 0xBF]) => 3,
            Some(i) if bytes[i] == b'{' => 0,
            None => return Err(GltfError::container(file, "file", "the file is empty")),
            Some(_) => {
                return Err(GltfError::container(
                    file,
                    "file start",
                    "not a glTF file: neither the GLB magic \"glTF\" nor a JSON object",
                ))
            }
        };
        let len = bytes.len();
        Ok(Container {
            kind: ContainerKind::Json,
            bytes,
            json: json_start..len,
            bin: None,
        })
    }
}

fn read_u32(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}

fn parse_glb(file: &Path, bytes: Vec<u8>) -> Result<Container, GltfError> {
    let truncated = |part, problem: String| Err(GltfError::container(file, part, problem));
    if bytes.len() < HEADER_LEN {
        return truncated(
            "GLB header",
            format!(
                "truncated: the file has {} bytes, the header alone needs 12",
                bytes.len()
            ),
        );
    }
    let version = read_u32(&bytes, 4);
    if version != 2 {
        return truncated(
            "GLB header",
            format!("GLB version {version} is not supported (only glTF 2.0)"),
        );
    }
    let declared = read_u32(&bytes, 8) as usize;
    if declared > bytes.len() {
        return truncated(
            "GLB header",
            format!(
                "truncated: the header declares {declared} bytes but the file has {}",
                bytes.len()
            ),
        );
    }
    let end = declared;
    let mut at = HEADER_LEN;
    let mut json = None;
    let mut bin = None;
    let mut index = 0;
    while at < end {
        if at + CHUNK_HEADER_LEN > end {
            return truncated(
                "GLB chunk header",
                format!("truncated: chunk {index} header at byte {at} runs past the end"),
            );
        }
        let len = read_u32(&bytes, at) as usize;
        let kind = read_u32(&bytes, at + 4);
        let data = at + CHUNK_HEADER_LEN;
        if data + len > end {
            return truncated(
                "GLB chunk",
                format!(
                    "truncated: chunk {index} at byte {at} declares {len} bytes but only {} remain",
                    end - data
                ),
            );
        }
        match (index, kind) {
            (0, CHUNK_JSON) => json = Some(data..data + len),
            (0, _) => {
                return truncated(
                    "GLB chunk 0",
                    format!("the first chunk must be JSON, found type 0x{kind:08X}"),
                )
            }
            (1, CHUNK_BIN) => bin = Some(data..data + len),
            // Unknown chunks must be ignored (glTF 2.0, section 4.4.3.1).
            _ => {}
        }
        at = data + len;
        index += 1;
    }
    let Some(mut json) = json else {
        return truncated("GLB chunk 0", "the file has no JSON chunk".into());
    };
    // Padding spaces after the JSON are not part of the text.
    while json.end > json.start && bytes[json.end - 1] == b' ' {
        json.end -= 1;
    }
    Ok(Container {
        kind: ContainerKind::Glb,
        bytes,
        json,
        bin,
    })
}

/// Packs a JSON text and an optional binary chunk into GLB bytes.
///
/// The JSON chunk is padded with spaces and the BIN chunk with zeros to 4-byte boundaries, as
/// the specification requires.
pub fn write_glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
    let pad = |n: usize| (4 - n % 4) % 4;
    let json_len = json.len() + pad(json.len());
    let bin_len = bin.map(|b| b.len() + pad(b.len()));
    let total =
        HEADER_LEN + CHUNK_HEADER_LEN + json_len + bin_len.map_or(0, |n| CHUNK_HEADER_LEN + n);
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(GLB_MAGIC);
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_len as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(json);
    out.resize(out.len() + pad(json.len()), b' ');
    if let (Some(bin), Some(bin_len)) = (bin, bin_len) {
        out.extend_from_slice(&(bin_len as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(bin);
        out.resize(out.len() + pad(bin.len()), 0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(bytes: Vec<u8>) -> Result<Container, String> {
        Container::parse(Path::new("t.glb"), bytes).map_err(|e| e.to_string())
    }

    #[test]
    fn glb_round_trips_through_write_and_parse() {
        let bytes = write_glb(br#"{"asset":{"version":"2.0"}}"#, Some(&[1, 2, 3]));
        assert_eq!(bytes.len() % 4, 0);
        let c = parse(bytes).unwrap();
        assert_eq!(c.kind, ContainerKind::Glb);
        assert_eq!(c.json_bytes(), br#"{"asset":{"version":"2.0"}}"#);
        // The BIN chunk keeps its zero padding: buffers declare their own byteLength.
        assert_eq!(c.bin_bytes().unwrap(), &[1, 2, 3, 0]);
    }

    #[test]
    fn truncated_glb_is_reported_with_sizes() {
        let mut bytes = write_glb(b"{}", Some(&[0; 64]));
        bytes.truncate(40);
        let err = parse(bytes).unwrap_err();
        assert!(err.contains("truncated"), "{err}");
        assert!(err.contains("GLB header"), "{err}");
        let err = parse(b"glTF\x02\x00".to_vec()).unwrap_err();
        assert!(err.contains("needs 12"), "{err}");
    }

    #[test]
    fn non_gltf_bytes_are_rejected() {
        let err = parse(b"\x89PNG\r\n".to_vec()).unwrap_err();
        assert!(err.contains("not a glTF file"), "{err}");
        assert!(parse(Vec::new()).unwrap_err().contains("empty"));
    }
}
