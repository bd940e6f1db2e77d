//! Bytes → glTF load, then FK, bounds, inspect, animation sampling, the writer (an empty pose
//! must give the input back) and a small render of whatever loads.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../exercise.rs"]
mod exercise;

fuzz_target!(|data: &[u8]| {
    exercise::load_and_use(data);
});
