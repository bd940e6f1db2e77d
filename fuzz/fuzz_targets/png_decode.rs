//! Bytes → PNG decode through the image reader `diff` and `check` use, and the camera record
//! a golden keeps in a tEXt chunk.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("rigpose-fuzz-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join("case.png");
    if std::fs::write(&path, data).is_ok() {
        let _ = rigpose::Rgba::read(&path);
        if let Ok(Some(text)) = rigpose::Rgba::read_text(&path, rigpose::FixedCamera::PNG_KEYWORD) {
            let _ = rigpose::FixedCamera::parse(&text);
        }
    }
});
