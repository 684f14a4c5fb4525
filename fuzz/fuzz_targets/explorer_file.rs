//! BRDF Explorer `.brdf` files: any text parses to a file or to a located error, and a parsed
//! file translates to GLSL at every precision without panicking.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(f) = shadelab::explorer::file::BrdfFile::parse(text, std::path::Path::new("fuzz.brdf")) {
            for p in shadelab::precision::Precision::ALL {
                let _ = shadelab::explorer::translate::function(&f, "explorer0", 0, p);
            }
        }
    }
});
