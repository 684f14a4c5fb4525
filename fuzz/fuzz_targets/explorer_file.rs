//! BRDF Explorer `.brdf` files, and the first wall of their confinement: any text parses to a
//! file (its shader translated at every precision on its syntax tree) or to a located error;
//! an accepted translation keeps the shader's lines where they were, and a scan of its tokens
//! that shares nothing with the translator finds no way out in it: no preprocessor
//! directive, no `gl_` name, no storage or layout qualifier, no barrier or atomic. (A name of
//! the pass's resources is no way out by itself: the region comes before them, so it would not
//! compile; the confine target holds the compiled side.)
#![no_main]
use libfuzzer_sys::fuzz_target;

/// Words a confined translation never holds: qualifiers that reach memory shared with other
/// invocations or the host, barriers and atomics.
const FORBIDDEN: &[&str] = &[
    "layout", "uniform", "buffer", "shared", "coherent", "volatile", "restrict", "readonly", "writeonly",
    "barrier", "memoryBarrier", "atomicAdd", "atomicExchange", "atomicCompSwap", "discard",
];

fn escape(code: &str) -> Option<String> {
    let words = code.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'));
    for w in words.filter(|w| !w.is_empty()) {
        if w.starts_with("gl_") || FORBIDDEN.contains(&w) {
            return Some(w.to_string());
        }
    }
    code.lines().find(|l| l.trim_start().starts_with('#')).map(|l| l.to_string())
}

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(f) = shadelab::models::brdf_file::file::BrdfFile::parse(text, std::path::Path::new("fuzz.brdf")) {
            for p in shadelab::base::precision::Precision::ALL {
                let code = f.code(p);
                assert_eq!(code.lines().count(), f.shader.lines().count(), "{p:?}");
                // Comments may say anything: the scan reads the code without them.
                let bare: String = strip_comments(code);
                assert_eq!(escape(&bare), None, "{p:?}: accepted:\n{code}");
            }
        }
    }
});

fn strip_comments(s: &str) -> String {
    let (mut out, b, mut i) = (String::new(), s.as_bytes(), 0);
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            i += 2;
            while i < b.len() && !(b[i] == b'*' && b.get(i + 1) == Some(&b'/')) {
                i += 1;
            }
            i += 2;
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}
