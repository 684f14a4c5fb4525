//! The translations compiled by glslangValidator (and the SPIR-V checked by spirv-val) inside a minimal compute shader, at each
//! precision: BRDF Explorer's 40 files, two files sharing helper names in one shader, and the
//! integer cases at f16.

use super::{translate, ParamType, Precision};
use std::path::{Path, PathBuf};
use std::process::Command;

pub const BRDF_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/brdf-explorer");
pub const ALL: [Precision; 3] = [Precision::F16, Precision::F32, Precision::F64];

/// One `.brdf` file: its name, shader block and parameters.
pub struct BrdfFile {
    pub name: String,
    pub shader: String,
    pub params: Vec<(String, ParamType)>,
}

impl BrdfFile {
    pub fn params(&self) -> Vec<(&str, ParamType)> {
        self.params.iter().map(|(n, t)| (n.as_str(), *t)).collect()
    }
}

/// The files of BRDF_DIR, read as shadelab's explorer::file reads them.
pub fn brdf_files() -> Vec<BrdfFile> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(BRDF_DIR)
        .expect("read the BRDF Explorer folder")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "brdf"))
        .collect();
    paths.sort();
    paths.iter().map(|p| read_brdf(p)).collect()
}

fn read_brdf(path: &Path) -> BrdfFile {
    let text = std::fs::read_to_string(path).unwrap();
    let (mut params, mut shader) = (Vec::new(), String::new());
    let mut block = "";
    for line in text.lines() {
        let t = line.trim();
        match t {
            "::begin parameters" | "::begin shader" => block = if t.ends_with("shader") { "shader" } else { "params" },
            "::end parameters" | "::end shader" => block = "",
            _ if block == "shader" => {
                shader.push_str(line);
                shader.push('\n');
            }
            _ if block == "params" && !t.is_empty() && !t.starts_with('#') => {
                let w: Vec<&str> = t.split_whitespace().collect();
                let ty = match w[0] {
                    "float" => ParamType::Float,
                    "bool" => ParamType::Bool,
                    "color" => ParamType::Color,
                    other => panic!("{}: parameter kind {other}", path.display()),
                };
                params.push((w[1].to_string(), ty));
            }
            _ => {}
        }
    }
    BrdfFile { name: path.file_name().unwrap().to_string_lossy().into_owned(), shader, params }
}

/// (scalar, vec3) type names of a precision.
fn types(p: Precision) -> (&'static str, &'static str) {
    match p {
        Precision::F16 => ("float16_t", "f16vec3"),
        Precision::F32 => ("float", "vec3"),
        Precision::F64 => ("double", "dvec3"),
    }
}

/// The project's f64 functions, as prototypes with trivial bodies, for every genDType.
fn double_stubs() -> String {
    let mut s = String::new();
    for t in ["double", "dvec2", "dvec3", "dvec4"] {
        for f in ["exp", "log", "sin", "cos", "tan", "asin", "acos", "exp2", "log2", "sinh", "cosh", "tanh", "radians", "degrees", "atan"] {
            s += &format!("{t} {f}_d({t} x);\n{t} {f}_d({t} x) {{ return x; }}\n");
        }
        s += &format!("{t} pow_d({t} x, {t} y);\n{t} pow_d({t} x, {t} y) {{ return x + y; }}\n");
        s += &format!("{t} atan2_d({t} y, {t} x);\n{t} atan2_d({t} y, {t} x) {{ return y + x; }}\n");
    }
    s
}

/// The f32 library as the driver's built-ins (MATH_F32_DRIVER: no #include, which
/// glslangValidator would not resolve): the `_f` names the translation calls at f32.
pub fn float_library() -> String {
    format!("#define MATH_F32_DRIVER 1\n{}\n", include_str!("../../../../glsl/math_f32.glsl"))
}

/// One translated snippet in a test shader: its code, prefix and parameters.
pub type Unit<'a> = (&'a str, &'a str, &'a [(&'a str, ParamType)]);

/// A compute shader around translated snippets, `main` calling each `{prefix}_BRDF`.
pub fn shader(units: &[Unit], p: Precision) -> String {
    let (ft, vt) = types(p);
    let mut s = String::from("#version 450\n");
    if p == Precision::F16 {
        s += "#extension GL_EXT_shader_explicit_arithmetic_types_float16 : require\n";
    }
    s += "layout(local_size_x = 1) in;\nlayout(std430, binding = 0) buffer Out { float result[]; };\n";
    if p == Precision::F64 {
        s += &double_stubs();
    }
    if p == Precision::F32 {
        s += &float_library();
    }
    let mut main = String::from("void main() {\n");
    for (k, (code, prefix, params)) in units.iter().enumerate() {
        for (n, t) in params.iter() {
            let ty = match t {
                ParamType::Float => ft,
                ParamType::Bool => "bool",
                ParamType::Color => vt,
            };
            s += &format!("{ty} {prefix}_{n};\n");
        }
        s += &format!("#line 1 {}\n{code}\n", k + 1);
        main += &format!("    {vt} v{k} = {prefix}_BRDF({vt}(0, 0, 1), {vt}(0, 1, 0), {vt}(0, 0, 1), {vt}(1, 0, 0), {vt}(0, 1, 0));\n");
        main += &format!("    result[{k}] = float(v{k}.x + v{k}.y + v{k}.z);\n");
    }
    s + "#line 100000\n" + &main + "}\n"
}

/// glslangValidator's verdict on `src`: Ok, or its messages.
pub fn compile(src: &str, name: &str) -> Result<(), String> {
    let dir = std::env::temp_dir().join(format!("glsl_ast_tests_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.comp"));
    std::fs::write(&file, src).unwrap();
    let out = Command::new("glslangValidator")
        .args(["-V", "--target-env", "vulkan1.1", "-S", "comp"])
        .arg(&file)
        .arg("-o")
        .arg(file.with_extension("spv"))
        .output()
        .expect("run glslangValidator");
    if !out.status.success() {
        return Err(format!("{}{}\n--- {}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr), file.display()));
    }
    let val =
        Command::new("spirv-val").args(["--target-env", "vulkan1.1"]).arg(file.with_extension("spv")).output().expect("run spirv-val");
    if !val.status.success() {
        return Err(format!(
            "spirv-val: {}{}\n--- {}",
            String::from_utf8_lossy(&val.stdout),
            String::from_utf8_lossy(&val.stderr),
            file.display()
        ));
    }
    Ok(())
}

fn name_of(p: Precision) -> &'static str {
    match p {
        Precision::F16 => "f16",
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    }
}

/// `code` with glsl/math_f32.glsl's calls back under the built-ins' names.
pub fn without_library_names(code: &str) -> String {
    let mut s = code.replace("atan2_f(", "atan(").replace("atan2_f (", "atan (");
    for f in crate::models::brdf_file::f32_math::REPLACED {
        s = s.replace(&format!("{f}_f("), &format!("{f}(")).replace(&format!("{f}_f ("), &format!("{f} ("));
    }
    s
}

/// At f32 each line is the original one but for the prefixes, the library's names of the
/// built-ins (and `const ` before an unqualified global).
fn same_lines_but_prefixes(name: &str, shader: &str, code: &str) {
    for (k, (a, b)) in shader.lines().zip(code.lines()).enumerate() {
        let b = without_library_names(&b.replace("brdfX_", ""));
        assert!(b == a || b.strip_prefix("const ") == Some(a), "{name} line {}: {a:?} became {b:?}", k + 1);
    }
}

#[test]
fn the_40_files_translate_and_compile_at_each_precision() {
    let files = brdf_files();
    assert_eq!(files.len(), 40, "BRDF Explorer's 40 files in {BRDF_DIR}");
    let mut failures = Vec::new();
    for f in &files {
        let params = f.params();
        for p in ALL {
            let code = match translate(&f.shader, &params, "brdfX", p) {
                Ok(c) => c,
                Err(e) => {
                    failures.push(format!("{} {}: {e}", f.name, name_of(p)));
                    continue;
                }
            };
            assert_eq!(code.lines().count(), f.shader.lines().count(), "{} {}: line count", f.name, name_of(p));
            if p == Precision::F32 {
                same_lines_but_prefixes(&f.name, &f.shader, &code);
            }
            let src = shader(&[(&code, "brdfX", &params)], p);
            if let Err(m) = compile(&src, &format!("{}_{}", f.name, name_of(p))) {
                failures.push(format!("{} {}: {m}", f.name, name_of(p)));
            }
        }
    }
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn two_files_with_the_same_helpers_compile_in_one_shader() {
    let files = brdf_files();
    let pick = |n: &str| files.iter().find(|f| f.name == n).unwrap();
    // Both define PI, sqr and BRDF; disney also its GTR and smithG helpers.
    let (a, b) = (pick("disney.brdf"), pick("d_ggx.brdf"));
    assert!(a.shader.contains("float sqr(") && b.shader.contains("BRDF("));
    let (pa, pb) = (a.params(), b.params());
    for p in ALL {
        let ca = translate(&a.shader, &pa, "brdfA", p).unwrap();
        let cb = translate(&b.shader, &pb, "brdfB", p).unwrap();
        let cc = translate(&a.shader, &pa, "brdfC", p).unwrap();
        let src = shader(&[(&ca, "brdfA", &pa), (&cb, "brdfB", &pb), (&cc, "brdfC", &pa)], p);
        compile(&src, &format!("pair_{}", name_of(p))).unwrap_or_else(|m| panic!("{}: {m}", name_of(p)));
    }
}
