//! BRDF Explorer `.brdf` files: any text parses to a file (translated at every precision on
//! its syntax tree) or to a located error; a translation keeps the shader's lines where they
//! were and holds no preprocessor directive.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(f) = shadelab::explorer::file::BrdfFile::parse(text, std::path::Path::new("fuzz.brdf")) {
            for p in shadelab::precision::Precision::ALL {
                let code = f.code(p);
                assert_eq!(code.lines().count(), f.shader.lines().count(), "{p:?}");
                assert!(!code.lines().any(|l| l.trim_start().starts_with('#')), "{p:?}");
            }
        }
    }
});
