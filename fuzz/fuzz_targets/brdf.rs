//! `[brdf]` files of `eval`: any text parses to a BRDF or to a located error.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = shadelab::scene::parse_brdf(text, std::path::Path::new("fuzz.toml"));
    }
});
