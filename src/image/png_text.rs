//! PNG `tEXt` chunks: a keyword and a line of Latin-1 text, which every PNG reader keeps apart
//! from the pixels (PIL's `Image.text`, `pngcheck -t`, libpng's `png_get_text`).
//!
//! A chunk is inserted right after `IHDR` of an encoded PNG, so the pixel data, and its bytes,
//! are those of the image without it; writing the same image and text gives the same bytes.
//! Reading stops at the first `IDAT`: text after the pixels is not looked at.

/// The 8 bytes every PNG starts with.
const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

/// Whether `bytes` start as a PNG does.
pub fn is_png(bytes: &[u8]) -> bool {
    bytes.starts_with(&SIGNATURE)
}

/// CRC-32 (ISO-HDLC, PNG's) of `bytes`.
fn crc32(bytes: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut table = [0u32; 256];
        let mut n = 0;
        while n < 256 {
            let mut c = n as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
                k += 1;
            }
            table[n] = c;
            n += 1;
        }
        table
    };
    !bytes.iter().fold(!0u32, |c, &b| {
        TABLE[((c ^ b as u32) & 0xff) as usize] ^ (c >> 8)
    })
}

/// Whether `keyword` is a valid `tEXt` keyword: 1 to 79 printable Latin-1 characters, no
/// leading, trailing or double spaces.
fn valid_keyword(keyword: &str) -> bool {
    (1..=79).contains(&keyword.len())
        && keyword.bytes().all(|b| (32..=126).contains(&b))
        && !keyword.starts_with(' ')
        && !keyword.ends_with(' ')
        && !keyword.contains("  ")
}

/// A chunk: its type, its data, and whether its CRC matches.
type Chunk<'a> = ([u8; 4], &'a [u8], bool);

/// The chunks of `png` before its first `IDAT`, `None` when it is not a PNG or a chunk is cut
/// short.
fn header_chunks(png: &[u8]) -> Option<Vec<Chunk<'_>>> {
    let mut rest = png.strip_prefix(&SIGNATURE)?;
    let mut chunks = Vec::new();
    while rest.len() >= 12 {
        let len = u32::from_be_bytes(rest[..4].try_into().ok()?) as usize;
        let kind: [u8; 4] = rest[4..8].try_into().ok()?;
        if kind == *b"IDAT" || kind == *b"IEND" {
            return Some(chunks);
        }
        let end = len.checked_add(12).filter(|&e| e <= rest.len())?;
        let data = &rest[8..8 + len];
        let crc = u32::from_be_bytes(rest[8 + len..end].try_into().ok()?);
        chunks.push((kind, data, crc == crc32(&rest[4..8 + len])));
        rest = &rest[end..];
    }
    None
}

/// `png` with a `tEXt` chunk `keyword` = `text` after its `IHDR`. `keyword` must be a valid
/// keyword and `text` ASCII without NUL (what this crate records); `None` otherwise, or when
/// `png` is not a PNG.
pub fn insert_text(png: &[u8], keyword: &str, text: &str) -> Option<Vec<u8>> {
    if !valid_keyword(keyword) || !text.is_ascii() || text.contains('\0') {
        return None;
    }
    let body = png.strip_prefix(&SIGNATURE)?;
    // IHDR is the first chunk: 13 bytes of data, 25 with length, type and CRC.
    if body.len() < 25 || &body[4..8] != b"IHDR" {
        return None;
    }
    let mut data = Vec::with_capacity(4 + keyword.len() + 1 + text.len());
    data.extend_from_slice(b"tEXt");
    data.extend_from_slice(keyword.as_bytes());
    data.push(0);
    data.extend_from_slice(text.as_bytes());
    let mut out = Vec::with_capacity(png.len() + data.len() + 8);
    out.extend_from_slice(&SIGNATURE);
    out.extend_from_slice(&body[..25]);
    out.extend_from_slice(&((data.len() - 4) as u32).to_be_bytes());
    out.extend_from_slice(&data);
    out.extend_from_slice(&crc32(&data).to_be_bytes());
    out.extend_from_slice(&body[25..]);
    Some(out)
}

/// The text of the first `tEXt` chunk named `keyword` before the pixels of `png` (Latin-1
/// decoded), `None` when there is none (a chunk whose CRC does not match counts as none).
pub fn read_text(png: &[u8], keyword: &str) -> Option<String> {
    header_chunks(png)?
        .into_iter()
        .filter(|(kind, _, crc_ok)| kind == b"tEXt" && *crc_ok)
        .find_map(|(_, data, _)| {
            let nul = data.iter().position(|&b| b == 0)?;
            (&data[..nul] == keyword.as_bytes())
                .then(|| data[nul + 1..].iter().map(|&b| b as char).collect())
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::io::Rgba;

    #[test]
    fn the_crc_is_pngs() {
        // The IEND chunk's CRC, in every PNG.
        assert_eq!(crc32(b"IEND"), 0xae42_6082);
    }

    #[test]
    fn a_chunk_reads_back_and_leaves_the_pixels_and_their_bytes_alone() {
        let image = Rgba::solid(3, 2, [10, 20, 30, 255]);
        let plain = image.encode_png();
        let tagged = insert_text(&plain, "rigpose:camera", "eye=1,2,3;target=0,0,0").unwrap();
        assert_eq!(
            read_text(&tagged, "rigpose:camera").as_deref(),
            Some("eye=1,2,3;target=0,0,0")
        );
        assert_eq!(read_text(&tagged, "Comment"), None);
        assert_eq!(read_text(&plain, "rigpose:camera"), None);
        assert_eq!(
            &tagged[tagged.len() - plain.len() + 33..],
            &plain[33..],
            "the chunks after IHDR are the same bytes"
        );
        let decoded = ::image::load_from_memory(&tagged).unwrap().into_rgba8();
        assert_eq!(decoded.into_raw(), image.pixels);
        // The png crate, a reader of its own, sees a standard tEXt chunk.
        let decoder = png::Decoder::new(std::io::Cursor::new(&tagged));
        let reader = decoder.read_info().unwrap();
        let texts = &reader.info().uncompressed_latin1_text;
        assert_eq!(texts.len(), 1);
        assert_eq!(texts[0].keyword, "rigpose:camera");
        assert_eq!(texts[0].text, "eye=1,2,3;target=0,0,0");
        // A damaged chunk is none; what is not a PNG has none.
        let mut damaged = tagged.clone();
        let at = 33 + 8 + "rigpose:camera".len() + 1 + 2;
        damaged[at] ^= 1;
        assert_eq!(read_text(&damaged, "rigpose:camera"), None);
        assert_eq!(read_text(b"not a png", "rigpose:camera"), None);
        assert_eq!(read_text(&tagged[..40], "rigpose:camera"), None);
        assert!(insert_text(&plain, "", "x").is_none());
        assert!(insert_text(&plain, "k", "caf\u{e9}").is_none());
    }
}
