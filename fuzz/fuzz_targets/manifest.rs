//! Bytes → `rigpose check` manifest parse (the public entry reads a file).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("rigpose-fuzz-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join("check.toml");
    if std::fs::write(&path, data).is_ok() {
        let _ = rigpose::load_manifest(&path);
    }
});
