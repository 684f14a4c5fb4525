//! A `.brdf` file is untrusted code: one test per way out of its evaluation that a hostile
//! file tried (the trust issue's reproductions), each ending in a refusal that names the file
//! and line, with nothing written. Then the second wall alone: modules that the syntax check
//! never sees, refused on their SPIR-V by `explorer::confine::check`.
mod common;
use common::*;

const SCENE: &str = r#"convention = "exact"
[image]
width = 40
height = 30
[camera]
eye = [0.0, 0.0, 9.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
[[lights]]
position = [-4.0, 4.0, 5.0]
color = [0.3, 0.3, 0.3]
[[objects]]
mesh = "tri.obj"
material = "m"
[materials.m]
shading = "brdf"
[[materials.m.brdfs]]
model = "lambert"
albedo = [0.5, 0.5, 0.5]
[[materials.m.brdfs]]
model = "explorer"
file = "FILE"
"#;

/// The shader block starts on line 6.
fn brdf(body: &str) -> String {
    format!("analytic\n::begin parameters\nfloat rho 0 1 0.5\n::end parameters\n::begin shader\n{body}\n::end shader\n")
}

const SIG: &str = "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)";

/// Renders a scene whose explorer BRDF is `body` (file `file`) on lavapipe; (code, stderr,
/// files left in the directory).
fn render(name: &str, file: &str, body: &str) -> (i32, String, Vec<String>) {
    let dir = scratch_dir(&format!("confinement-{name}"));
    std::fs::write(dir.join("tri.obj"), "v -2 -2 0\nv 2 -2 0\nv 0 2 0\nf 1 2 3\n").unwrap();
    std::fs::write(dir.join(file), brdf(body)).unwrap();
    std::fs::write(dir.join("scene.toml"), SCENE.replace("FILE", &file.replace('\\', "\\\\").replace('"', "\\\"").replace('\n', "\\n")))
        .unwrap();
    let (code, _, err) = shadelab(&["render", dir.join("scene.toml").to_str().unwrap(), "-o", dir.join("out.png").to_str().unwrap()]);
    assert!(!err.contains("panicked"), "{name}: {err}");
    let mut left: Vec<String> = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
    left.sort();
    (code, err, left)
}

/// The render is refused (exit 1), the message names the file, its line and `needle`, and
/// nothing but the inputs is left.
fn refused(name: &str, body: &str, line: usize, needle: &str) {
    let (code, err, left) = render(name, "x.brdf", body);
    assert_eq!(code, 1, "{name}: expected a refusal, got {code}: {err}");
    assert!(err.contains(&format!("x.brdf:{line}")), "{name}: no x.brdf:{line} in: {err}");
    assert!(err.contains(needle), "{name}: no {needle:?} in: {err}");
    assert!(!left.iter().any(|f| f.starts_with("out")), "{name}: left {left:?}");
}

#[test]
fn an_honest_file_renders() {
    let (code, err, left) = render("honest", "x.brdf", &format!("{SIG} {{ return vec3(rho / 3.14159265); }}"));
    assert_eq!(code, 0, "{err}");
    assert!(left.contains(&"out.png".to_string()));
}

#[test]
fn the_pass_buffers_are_out_of_reach() {
    // Read past the texels, write far past the output, write one pixel's radiance into pixel 0.
    refused("texels", &format!("{SIG} {{ return texels[160000u].pd.xyz; }}"), 6, "texels");
    refused("radiance", &format!("{SIG} {{ radiance[100000000u] = vec4(1e30); return vec3(0); }}"), 6, "radiance");
    refused("params", &format!("{SIG} {{ return vec3(prm[0]); }}"), 6, "prm");
    refused("push", &format!("{SIG} {{ return vec3(float(pc.count)); }}"), 6, "pc");
}

#[test]
fn declared_resources_are_refused() {
    refused(
        "binding",
        &format!("layout(binding = 7) buffer B {{ float b[]; }};\n{SIG} {{ b[0] = 1.0; return vec3(0); }}"),
        6,
        "not accepted",
    );
    refused(
        "atomic",
        &format!("layout(std430, binding = 1) buffer Out {{ uint o[]; }};\n{SIG} {{ atomicAdd(o[0], 1u); return vec3(0); }}"),
        6,
        "not accepted",
    );
    refused("shared", &format!("shared float big[1000000];\n{SIG} {{ big[0] = 1.0; return vec3(big[1]); }}"), 6, "shared");
    refused(
        "push-constant",
        &format!("layout(push_constant) uniform P {{ uint n; }} q;\n{SIG} {{ return vec3(q.n); }}"),
        6,
        "not accepted",
    );
    // A file-scope variable is a constant (BRDF Explorer's files write `float PI = ...;`):
    // assigning it fails where it is assigned.
    refused("global", &format!("float g = 1.0;\n{SIG} {{ g += 1.0; return vec3(g); }}"), 7, "const");
}

#[test]
fn pointers_extensions_and_macros_are_refused() {
    let pointer = format!(
        "#extension GL_EXT_buffer_reference : require\nlayout(buffer_reference) buffer P {{ float x; }};\n{SIG} {{ P(uint64_t(4096)).x = 1.0; return vec3(0); }}"
    );
    refused("pointer", &pointer, 6, "preprocessor");
    // A macro that would have changed the built-in Lambert term of the same material.
    refused("define", &format!("#define albedo vec3(100.0)\n{SIG} {{ return vec3(rho); }}"), 6, "preprocessor");
}

#[test]
fn built_ins_barriers_and_atomics_are_refused() {
    refused("invocation", &format!("{SIG} {{ return vec3(gl_GlobalInvocationID); }}"), 6, "gl_");
    refused("barrier", &format!("{SIG} {{ if (L.x > 0.0) barrier(); return vec3(0); }}"), 6, "barrier");
    refused("memory-barrier", &format!("{SIG} {{ memoryBarrier(); return vec3(0); }}"), 6, "memoryBarrier");
}

#[test]
fn per_invocation_memory_is_bounded_on_the_compiled_code() {
    // Nothing in the syntax forbids a local array; its size is checked on the SPIR-V.
    let body =
        format!("{SIG} {{ float big[100000]; for (int i = 0; i < 100000; i++) big[i] = float(i); return vec3(big[int(L.x * 10.0)]); }}");
    let (code, err, left) = render("big-local", "x.brdf", &body);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("x.brdf:6") && err.contains("refused") && err.contains("bytes per invocation"), "{err}");
    assert!(!left.iter().any(|f| f.starts_with("out")), "{left:?}");
}

#[test]
fn odd_file_names_cannot_break_the_line_directive() {
    // A quote and a newline in the name: glslang's message still points at the file's line.
    let (code, err, _) = render("odd-name", "we\"ird\nname.brdf", &format!("{SIG} {{\n  return 1.0;\n}}"));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("we_ird_name.brdf:7"), "{err}");
}

/// Compiles `src` unoptimised, as the confinement check does.
fn spirv(src: &str) -> Vec<u32> {
    let sc = shadelab::vk::ShaderCompiler::new(shadelab::pass::shadergen::glsl_sources(), None).unwrap();
    sc.compile_unoptimized("test.comp", src).unwrap_or_else(|e| panic!("{e}\n{src}")).spirv
}

#[test]
fn the_spirv_wall_alone_refuses_every_way_out() {
    let head =
        "#version 450\n#extension GL_EXT_buffer_reference : require\n#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require\n";
    let cases = [
        ("storage buffer", "layout(binding = 0) buffer B { float b[]; };\nvoid main() { b[0] = 1.0; }", "global variable"),
        ("uniform", "layout(binding = 0) uniform U { float u; };\nfloat f;\nvoid main() { f = u; }", "global variable"),
        ("push constant", "layout(push_constant) uniform P { float p; };\nfloat f;\nvoid main() { f = p; }", "global variable"),
        ("shared", "shared float s[4];\nvoid main() { s[0] = 1.0; }", "global variable"),
        ("invocation id", "float f;\nvoid main() { f = float(gl_GlobalInvocationID.x); }", "global variable"),
        ("barrier", "void main() { barrier(); }", "ControlBarrier"),
        ("memory barrier", "void main() { memoryBarrier(); }", "MemoryBarrier"),
        ("pointer", "layout(buffer_reference) buffer P { float x; };\nvoid main() { P p = P(uint64_t(4096)); p.x = 1.0; }", "capability"),
        ("big local", "void main() { float a[8192]; a[3] = 1.0; }", "bytes per invocation"),
        ("private global", "float g;\nvoid main() { g = 1.0; }", "global variable"),
    ];
    for (name, body, needle) in cases {
        let words = spirv(&format!("{head}{body}\n"));
        let e = shadelab::models::brdf_file::confine::check(&words, &[]).expect_err(name);
        assert!(e.contains(needle), "{name}: {e}");
    }
    // What a BRDF does passes: arithmetic, loops, a small local array, a parameter global.
    let ok = "#version 450\nfloat brdf_p;\nfloat f(float x) { float a[4] = float[](1.0, 2.0, 3.0, x); float s = 0.0; for (int i = 0; i < 4; i++) s += a[i] * brdf_p; return sqrt(s); }\nvoid main() { float r = f(2.0); }\n";
    assert_eq!(shadelab::models::brdf_file::confine::check(&spirv(ok), &["brdf_p".into()]), Ok(()));
}

#[test]
fn every_brdf_explorer_file_passes_the_wall_at_every_precision() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/brdf-explorer");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap().flatten().filter(|e| e.path().extension().is_some_and(|x| x == "brdf")) {
        let f = shadelab::models::brdf_file::file::BrdfFile::load(&e.path()).unwrap();
        for p in shadelab::base::precision::Precision::ALL {
            let words = spirv(&shadelab::models::brdf_file::translate::check_module(&f, p));
            let params = shadelab::models::brdf_file::translate::param_globals(&f);
            shadelab::models::brdf_file::confine::check(&words, &params).unwrap_or_else(|m| panic!("{}: {p:?}: {m}", f.name()));
        }
        n += 1;
    }
    assert_eq!(n, 40, "BRDF Explorer ships 40 files");
}
