//! The `.brdf` confinement: a mutated shader body either fails the syntax-tree check, fails to
//! compile, is refused on its SPIR-V, or passes `explorer::confine::check`; and whatever that
//! check passes, an independent scan of the raw words (`confine::raw_scan`) finds nothing in
//! it that reaches beyond the invocation. A crash or an accepted escape fails the target.
#![no_main]
use libfuzzer_sys::fuzz_target;
use shadelab::models::brdf_file::{confine, file::BrdfFile, translate};
use std::sync::OnceLock;

fn compiler() -> &'static shadelab::vk::ShaderCompiler {
    static C: OnceLock<shadelab::vk::ShaderCompiler> = OnceLock::new();
    C.get_or_init(|| shadelab::vk::ShaderCompiler::new(shadelab::pass::shadergen::glsl_sources(), None).unwrap())
}

fuzz_target!(|data: &[u8]| {
    let Ok(body) = std::str::from_utf8(data) else { return };
    // A whole .brdf file (make fuzz seeds from BRDF Explorer's 40), or a shader body.
    let text = if body.starts_with("analytic") {
        body.to_string()
    } else {
        format!("analytic\n::begin parameters\nfloat rho 0 1 0.5\ncolor c 1 1 1\n::end parameters\n::begin shader\n{body}\n::end shader\n")
    };
    let Ok(f) = BrdfFile::parse(&text, std::path::Path::new("fuzz.brdf")) else { return };
    // One precision per input (glslang's compile is most of an execution's time); the
    // translation above ran at all three.
    let p = shadelab::base::precision::Precision::ALL[data.len() % 3];
    let Ok(c) = compiler().compile_unoptimized("fuzz.comp", &translate::check_module(&f, p)) else { return };
    if confine::check(&c.spirv, &translate::param_globals(&f)).is_ok() {
        assert_eq!(confine::raw_scan(&c.spirv), None, "{p:?}: an escape passed the check:\n{body}");
    }
});
