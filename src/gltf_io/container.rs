//! The two glTF containers: a `.gltf` JSON text, or a binary `.glb` with a JSON chunk and an
//! optional BIN chunk.
//!
//! The container is told apart by its first bytes, not by the file name, and the original bytes
//! are kept so a writer can reproduce everything it does not change. A GLB can also be opened
//! with its BIN chunk left on disk ([`Container::open_glb`]): only the header and the JSON
//! chunk are read, byte ranges of the BIN chunk are read when an accessor needs them, and a
//! writer copies the chunk from the input file to its output without holding it in memory.
//!
//! Ranges of a BIN chunk left on disk are read through a read-only map of the file, made when
//! the first range is asked for, rather than copied with `read(2)` into fresh memory: a
//! million-triangle character's vertex and index views are 46 MB that the kernel would
//! otherwise zero, fault in and copy (over half of `rigpose inspect`'s time). The map's pages
//! are the page cache's own. What that costs in safety, and why it is acceptable:
//!
//! - Every byte handed out still lies inside the range the caller checked against the chunk,
//!   and the chunk against the declared file length, exactly as with a read: the map covers
//!   the declared length and is only made when the file is at least that long when mapped
//!   (otherwise ranges are read, and fail as they did).
//! - A file that another process rewrites while it is mapped shows the new bytes. The decoders
//!   treat the bytes as untrusted input: each value is copied out once and every check
//!   (index ranges, joint ranges, finite floats) is made on the copy that is used, so torn or
//!   changed data can make a wrong model or an error, as a file changed between two `read`s
//!   can, never a read out of bounds.
//! - A file truncated while it is mapped makes the kernel end the process with `SIGBUS` when
//!   a vanished page is touched (a `read` would have failed with an error instead). Models are
//!   regular files (the loader refuses anything else, which could not be mapped anyway) read
//!   within milliseconds of being opened; a caller that must survive a file shrinking under it
//!   sets `RIGPOSE_NO_MMAP=1`, and ranges are read as before.
//!
//! A load that decodes every accessor once and keeps only what it decoded (a render, see
//! [`Container::read_pieces`]) reads the streamed accessors' bytes with `pread(2)` instead, a
//! piece at a time into one small buffer a thread ([`Container::read_piece`]): their pages of
//! the map are then never touched, so the file never sits in the process's memory beside its
//! decoded copy, and no page has to be faulted in or dropped again. Dropping them with
//! `madvise(MADV_DONTNEED)` after each piece, as this did before, cost a page fault for every
//! sixteen pages read and a TLB shoot-down on the other core for every 256 kB dropped (666 of
//! each in a 1.19M-triangle render); a `pread` copies the piece from the page cache instead.
//! A file cut short meanwhile is then an error for those accessors, not a `SIGBUS`.

use std::borrow::Cow;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom, Write};
use std::ops::Range;
use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock};

use memmap2::{Mmap, MmapOptions};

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
    /// For a GLB opened with its BIN chunk on disk: the open file, whose first `bytes.len()`
    /// bytes are `bytes` (the header and the JSON chunk); ranges beyond (`bin` among them) are
    /// read from it on demand.
    pub(crate) disk: Option<OnDisk>,
}

/// The input file of a GLB whose BIN chunk was left on disk.
#[derive(Debug, Clone)]
pub(crate) struct OnDisk {
    file: Arc<Mutex<File>>,
    /// The file's length as its header declares it (checked against the file): the end of
    /// what a full read would have kept.
    pub len: usize,
    /// The file's first `len` bytes mapped read-only, made on the first range read; `None`
    /// when the file cannot be mapped (or is no longer `len` bytes long, or mapping is turned
    /// off), and ranges are then read. See the module's notes on safety.
    map: Arc<OnceLock<Option<Mmap>>>,
    /// The file again (its own descriptor, so positioned reads need no lock), when the load
    /// reads its streamed accessors in pieces (see [`Container::read_pieces`]).
    pieces: Option<Arc<File>>,
}

impl OnDisk {
    /// The mapped file, mapping it on the first call.
    fn mapped(&self) -> Option<&Mmap> {
        self.map
            .get_or_init(|| {
                if std::env::var_os("RIGPOSE_NO_MMAP").is_some_and(|v| v != "0") || self.len == 0 {
                    return None;
                }
                let file = self.file.lock().unwrap_or_else(|e| e.into_inner());
                // A file already shorter than its header said is read, and fails, as before.
                let now = file.metadata().ok()?.len();
                if now < self.len as u64 {
                    return None;
                }
                // SAFETY: the map is read-only and no longer than the file is now. Its bytes
                // are only ever read as plain bytes, each copied out and checked where used,
                // so bytes another process changes meanwhile cannot break memory safety; a
                // file truncated meanwhile ends the process with SIGBUS rather than an error
                // (see the module's notes, and `RIGPOSE_NO_MMAP`).
                unsafe { MmapOptions::new().len(self.len).map(&*file) }.ok()
            })
            .as_ref()
    }
}

impl Container {
    /// The JSON text.
    pub fn json_bytes(&self) -> &[u8] {
        &self.bytes[self.json.clone()]
    }

    /// The GLB BIN chunk, if any and if it is in memory (`None` for a file opened with its
    /// BIN chunk on disk: [`Container::bin_data`] reads it).
    pub fn bin_bytes(&self) -> Option<&[u8]> {
        self.bin.clone().and_then(|r| self.bytes.get(r))
    }

    /// Whether the BIN chunk (and anything after it) was left in the input file.
    pub fn bin_on_disk(&self) -> bool {
        self.disk.is_some()
    }

    /// The GLB BIN chunk, if any, read from the input file when it was left there.
    pub(crate) fn bin_data(&self) -> std::io::Result<Option<Cow<'_, [u8]>>> {
        match &self.bin {
            None => Ok(None),
            Some(r) => self.range(r.clone()).map(Some),
        }
    }

    /// Bytes `range` of the file (inside the GLB's declared length), from memory or from the
    /// input file. The caller checked the range against the chunk it lies in, so what is
    /// allocated is what the file holds.
    pub(crate) fn range(&self, range: Range<usize>) -> std::io::Result<Cow<'_, [u8]>> {
        if let Some(b) = self.bytes.get(range.clone()) {
            return Ok(Cow::Borrowed(b));
        }
        let Some(disk) = &self.disk else {
            return Err(past_end());
        };
        if range.start > range.end || range.end > disk.len {
            return Err(past_end());
        }
        if let Some(map) = disk.mapped() {
            // The map is `disk.len` bytes long: the range lies inside it.
            return Ok(Cow::Borrowed(&map[range]));
        }
        let mut out = vec![0; range.len()];
        let mut file = disk.file.lock().unwrap_or_else(|e| e.into_inner());
        file.seek(SeekFrom::Start(range.start as u64))?;
        file.read_exact(&mut out)?;
        Ok(Cow::Owned(out))
    }

    /// Has the accessors that are decoded in a stream (see `accessor::in_pieces`) read piece by
    /// piece with `pread(2)` ([`Container::read_piece`]) rather than through the map, for a load
    /// that decodes every accessor once and keeps only what it decoded (a render): then a big
    /// file's pages and their decoded copy are never both resident. Other loads keep reading
    /// the map, since they may read an interleaved buffer's bytes again for its next attribute
    /// (`inspect`), and a second pass over mapped pages costs nothing.
    pub(crate) fn read_pieces(&mut self, yes: bool) {
        if let Some(d) = &mut self.disk {
            d.pieces = None;
            if yes {
                let file = d.file.lock().unwrap_or_else(|e| e.into_inner());
                d.pieces = file.try_clone().ok().map(Arc::new);
            }
        }
    }

    /// When [`Container::read_pieces`] asked for it, reads `bytes` (a slice of what
    /// [`Container::range`] lent from the map) from the file into `buf`, which grows to hold
    /// it, and returns the copy; `None` for bytes that are not the map's, or when pieces are
    /// not read (the caller reads `bytes` where they are). An error when the read fails: a
    /// file that shrank after it was opened is an error, where reading its map would have
    /// ended the process with `SIGBUS`.
    pub(crate) fn read_piece<'a>(
        &self,
        bytes: &[u8],
        buf: &'a mut Vec<u8>,
    ) -> Option<std::io::Result<&'a [u8]>> {
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileExt;
            let disk = self.disk.as_ref()?;
            let file = disk.pieces.as_ref()?;
            let map = disk.map.get()?.as_ref()?;
            let (base, start) = (map.as_ptr() as usize, bytes.as_ptr() as usize);
            if start < base || start + bytes.len() > base + map.len() {
                return None;
            }
            if buf.len() < bytes.len() {
                buf.resize(bytes.len(), 0);
            }
            let (at, out) = ((start - base) as u64, &mut buf[..bytes.len()]);
            Some(match file.read_exact_at(out, at) {
                Ok(()) => Ok(out),
                Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
                    Err(std::io::Error::new(
                        e.kind(),
                        format!(
                            "the file ended before byte {} (did it change while it was read?)",
                            at + out.len() as u64
                        ),
                    ))
                }
                Err(e) => Err(e),
            })
        }
        #[cfg(not(unix))]
        {
            let _ = (bytes, buf);
            None
        }
    }

    /// Copies bytes `range` of the file to `out` (the kernel copies file to file where it
    /// can), failing if the input no longer holds them.
    pub(crate) fn copy_range(&self, range: Range<usize>, out: &mut File) -> std::io::Result<()> {
        let Some(disk) = &self.disk else {
            let b = self.bytes.get(range).ok_or_else(past_end)?;
            return out.write_all(b);
        };
        if range.start > range.end || range.end > disk.len {
            return Err(past_end());
        }
        let mut file = disk.file.lock().unwrap_or_else(|e| e.into_inner());
        file.seek(SeekFrom::Start(range.start as u64))?;
        let want = range.len() as u64;
        let copied = std::io::copy(&mut (&mut *file).take(want), out)?;
        if copied != want {
            return Err(std::io::Error::new(
                std::io::ErrorKind::UnexpectedEof,
                format!("the input file ended after {copied} of {want} bytes (did it change?)"),
            ));
        }
        Ok(())
    }

    /// The first `declared` bytes of the file, in memory or read from disk (a full read of
    /// a file opened with its BIN chunk on disk).
    pub(crate) fn whole(&self) -> std::io::Result<Cow<'_, [u8]>> {
        match &self.disk {
            None => Ok(Cow::Borrowed(&self.bytes)),
            Some(d) => self.range(0..d.len).map(|b| {
                let mut v = self.bytes.clone();
                v.extend_from_slice(&b[self.bytes.len().min(b.len())..]);
                Cow::Owned(v)
            }),
        }
    }

    /// The file's length as the container declares it (the bytes a full read keeps).
    pub(crate) fn len(&self) -> usize {
        self.disk.as_ref().map_or(self.bytes.len(), |d| d.len)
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
            disk: None,
        })
    }

    /// Opens GLB `file` (already open as `handle`, `file_len` bytes long, starting with the
    /// 12 bytes `head`) reading only its header and JSON chunk: the BIN chunk stays on disk.
    /// Every check [`Container::parse`] makes is made, with the same messages.
    pub(crate) fn open_glb(
        file: &Path,
        handle: File,
        file_len: u64,
        head: &[u8],
    ) -> Result<Container, GltfError> {
        let io = |e| GltfError::io(file, "cannot read", e);
        let available = usize::try_from(file_len).unwrap_or(usize::MAX);
        let mut reader = BufReader::with_capacity(4096, handle);
        let mut pos = head.len() as u64;
        let (json, bin, end) = glb_layout(file, head, available, |at, out| {
            // Chunk headers are 8 bytes each: a relative seek keeps the buffer when it can.
            reader.seek_relative(at as i64 - pos as i64)?;
            reader.read_exact(out)?;
            pos = at as u64 + out.len() as u64;
            Ok(())
        })
        .map_err(|e| e.map_io(io))?;
        let mut handle = reader.into_inner();
        let mut bytes = vec![0; json.end];
        handle.seek(SeekFrom::Start(0)).map_err(io)?;
        handle.read_exact(&mut bytes).map_err(io)?;
        let json = trim_padding(&bytes, json);
        Ok(Container {
            kind: ContainerKind::Glb,
            bytes,
            json,
            bin,
            disk: Some(OnDisk {
                file: Arc::new(Mutex::new(handle)),
                len: end,
                map: Arc::new(OnceLock::new()),
                pieces: None,
            }),
        })
    }
}

fn past_end() -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::UnexpectedEof,
        "the range lies past the end of the file",
    )
}

fn read_u32(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}

/// A failure while reading a GLB's layout: a problem with the file, or an I/O error.
enum LayoutError {
    Invalid(GltfError),
    Io(std::io::Error),
}

impl LayoutError {
    fn map_io(self, io: impl FnOnce(std::io::Error) -> GltfError) -> GltfError {
        match self {
            LayoutError::Invalid(e) => e,
            LayoutError::Io(e) => io(e),
        }
    }
}

/// Walks the chunks of a GLB whose first bytes are `head` and of which `available` bytes
/// exist, reading each 8-byte chunk header with `read_at(offset, buffer)`: the JSON chunk's
/// range (padding included), the BIN chunk's, and the declared end of the file.
#[allow(clippy::type_complexity)]
fn glb_layout(
    file: &Path,
    head: &[u8],
    available: usize,
    mut read_at: impl FnMut(usize, &mut [u8; 8]) -> std::io::Result<()>,
) -> Result<(Range<usize>, Option<Range<usize>>, usize), LayoutError> {
    let truncated = |part, problem: String| {
        Err(LayoutError::Invalid(GltfError::container(
            file, part, problem,
        )))
    };
    if head.len() < HEADER_LEN {
        return truncated(
            "GLB header",
            format!(
                "truncated: the file has {} bytes, the header alone needs 12",
                head.len()
            ),
        );
    }
    let version = read_u32(head, 4);
    if version != 2 {
        return truncated(
            "GLB header",
            format!("GLB version {version} is not supported (only glTF 2.0)"),
        );
    }
    let declared = read_u32(head, 8) as usize;
    if declared > available {
        return truncated(
            "GLB header",
            format!("truncated: the header declares {declared} bytes but the file has {available}"),
        );
    }
    let end = declared;
    let mut at = HEADER_LEN;
    let mut json = None;
    let mut bin = None;
    let mut index = 0;
    let mut header = [0u8; 8];
    while at < end {
        if at + CHUNK_HEADER_LEN > end {
            return truncated(
                "GLB chunk header",
                format!("truncated: chunk {index} header at byte {at} runs past the end"),
            );
        }
        read_at(at, &mut header).map_err(LayoutError::Io)?;
        let len = read_u32(&header, 0) as usize;
        let kind = read_u32(&header, 4);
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
    let Some(json) = json else {
        return truncated("GLB chunk 0", "the file has no JSON chunk".into());
    };
    Ok((json, bin, end))
}

/// The JSON chunk's range without the padding spaces after the text.
fn trim_padding(bytes: &[u8], mut json: Range<usize>) -> Range<usize> {
    while json.end > json.start && bytes[json.end - 1] == b' ' {
        json.end -= 1;
    }
    json
}

fn parse_glb(file: &Path, bytes: Vec<u8>) -> Result<Container, GltfError> {
    let head = &bytes[..bytes.len().min(HEADER_LEN)];
    let (json, bin, _) = glb_layout(file, head, bytes.len(), |at, out| {
        out.copy_from_slice(&bytes[at..at + CHUNK_HEADER_LEN]);
        Ok(())
    })
    .map_err(|e| e.map_io(|e| GltfError::io(file, "cannot read", e)))?;
    let json = trim_padding(&bytes, json);
    Ok(Container {
        kind: ContainerKind::Glb,
        bytes,
        json,
        bin,
        disk: None,
    })
}

/// Packs a JSON text and an optional binary chunk into GLB bytes.
///
/// The JSON chunk is padded with spaces and the BIN chunk with zeros to 4-byte boundaries, as
/// the specification requires.
pub fn write_glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
    let mut out = glb_head(json, bin.map(<[u8]>::len));
    if let Some(bin) = bin {
        out.reserve(bin.len() + 3);
        out.extend_from_slice(bin);
        out.resize(out.len() + pad4(bin.len()), 0);
    }
    out
}

/// Zero to three: what pads `n` bytes to a 4-byte boundary.
fn pad4(n: usize) -> usize {
    (4 - n % 4) % 4
}

/// The bytes of a GLB up to its BIN chunk's data: the header, the padded JSON chunk and, for a
/// BIN chunk of `bin_len` bytes (before padding), its chunk header. [`write_glb`] is these
/// bytes, the BIN data and its zero padding.
pub(crate) fn glb_head(json: &[u8], bin_len: Option<usize>) -> Vec<u8> {
    let json_len = json.len() + pad4(json.len());
    let bin_len = bin_len.map(|n| n + pad4(n));
    let total =
        HEADER_LEN + CHUNK_HEADER_LEN + json_len + bin_len.map_or(0, |n| CHUNK_HEADER_LEN + n);
    let mut out = Vec::with_capacity(HEADER_LEN + 2 * CHUNK_HEADER_LEN + json_len);
    out.extend_from_slice(GLB_MAGIC);
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_len as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(json);
    out.resize(out.len() + pad4(json.len()), b' ');
    if let Some(bin_len) = bin_len {
        out.extend_from_slice(&(bin_len as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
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

    #[test]
    fn pieces_read_from_the_file_are_the_mapped_bytes_and_only_when_asked_for() {
        let bin: Vec<u8> = (0..600_000u32).map(|i| (i * 7 % 251) as u8).collect();
        let bytes = write_glb(br#"{"asset":{"version":"2.0"}}"#, Some(&bin));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.glb");
        std::fs::write(&path, &bytes).unwrap();
        let open = || {
            // As the loader hands it over: the 12 header bytes already read.
            let mut file = File::open(&path).unwrap();
            file.seek(SeekFrom::Start(12)).unwrap();
            Container::open_glb(&path, file, bytes.len() as u64, &bytes[..12]).unwrap()
        };
        let mut c = open();
        let bin_range = c.bin.clone().unwrap();
        let mut buf = Vec::new();
        // Not asked for: the caller reads the map.
        match c.range(bin_range.clone()).unwrap() {
            Cow::Borrowed(mapped) => assert!(c.read_piece(&mapped[10..20], &mut buf).is_none()),
            Cow::Owned(_) => panic!("a GLB on disk is mapped"),
        }
        c.read_pieces(true);
        let mapped = match c.range(bin_range.clone()).unwrap() {
            Cow::Borrowed(b) => b,
            Cow::Owned(_) => panic!("a GLB on disk is mapped"),
        };
        for (from, to) in [(0, 1), (5, 262_149), (262_149, 600_000), (599_999, 600_000)] {
            let got = c
                .read_piece(&mapped[from..to], &mut buf)
                .unwrap()
                .unwrap()
                .to_vec();
            assert_eq!(got, bin[from..to], "bytes {from}..{to}");
        }
        // The buffer only grows, and a shorter piece reads only its own bytes.
        assert!(buf.len() >= 337_851);
        assert_eq!(
            c.read_piece(&mapped[3..6], &mut buf).unwrap().unwrap(),
            &bin[3..6]
        );
        // Bytes that are not the map's are refused (the caller then reads them where they are).
        let elsewhere = bin.clone();
        assert!(c.read_piece(&elsewhere[..10], &mut buf).is_none());
        // A file cut short after it was opened: the piece past its new end is an error that
        // says so (its map would end the process with SIGBUS when read there).
        std::fs::OpenOptions::new()
            .write(true)
            .open(&path)
            .unwrap()
            .set_len(100_000)
            .unwrap();
        let err = c
            .read_piece(&mapped[200_000..200_100], &mut buf)
            .unwrap()
            .unwrap_err();
        assert!(err.to_string().contains("ended before byte"), "{err}");
        c.read_pieces(false);
        match c.range(bin_range).unwrap() {
            Cow::Borrowed(mapped) => assert!(c.read_piece(&mapped[..10], &mut buf).is_none()),
            Cow::Owned(_) => panic!("a GLB on disk is mapped"),
        }
    }
}
