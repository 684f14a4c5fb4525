//! Scene files: any text parses to a scene or to a located error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = shadelab::scene::Scene::parse(text, std::path::Path::new("fuzz.toml"));
    }
});
