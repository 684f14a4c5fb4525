//! A `.brdf` file's GLSL in the generated shader. The file's code, translated on its syntax
//! tree to each precision (`glsl_ast`: types and literals promoted, the f64 path's own
//! functions, integer arithmetic kept integer, every top-level name and parameter under the
//! file's prefix), goes into a *user region* that every shader carrying it places right after
//! `confined_prefix`, before any of the pass's resources, macros or functions: there is nothing
//! of the pass for it to name. `confine::check` proves the same on the compiled region. The
//! pass reaches the file through a wrapper, after its own declarations, that sets the
//! parameters from the scene constants and calls the file's BRDF.
use super::file::{BrdfFile, ParamKind};
use crate::base::precision::Precision;
use crate::models::brdf_file::f32_math::F32Math;
use std::fmt::Write;

/// GLSL type names of a precision: (scalar, vec3).
pub fn types(p: Precision) -> (&'static str, &'static str) {
    match p {
        Precision::F64 => ("double", "dvec3"),
        Precision::F16 => ("float16_t", "f16vec3"),
        Precision::F32 => ("float", "vec3"),
    }
}

/// The start of every shader that carries user code, and of its confinement check: the
/// version, the precision's arithmetic and the f64 and f32 paths' functions, which the
/// translated code calls (at f32 `math`'s: the library's or, under MATH_F32_DRIVER, the
/// driver's built-ins). Nothing here is a resource.
pub fn confined_prefix(p: Precision, with_user_code: bool, math: F32Math) -> String {
    let mut s = String::from("#version 450\n");
    if p == Precision::F16 {
        s.push_str("#extension GL_EXT_shader_explicit_arithmetic_types_float16 : require\n");
    }
    s.push_str("#extension GL_GOOGLE_cpp_style_line_directive : enable\n");
    if with_user_code && p == Precision::F64 {
        s.push_str("#include \"math_f64.glsl\"\n");
    }
    if with_user_code && p == Precision::F32 {
        if math == F32Math::Driver {
            s.push_str("#define MATH_F32_DRIVER 1\n");
        }
        s.push_str("#include \"math_f32.glsl\"\n");
    }
    s
}

/// A name glslang's `#line` directive can hold: quotes, backslashes and control characters
/// would end or bend its string, so only plain characters pass.
pub fn line_name(file: &BrdfFile) -> String {
    file.name().chars().take(120).map(|c| if c.is_ascii_alphanumeric() || "._+-@".contains(c) { c } else { '_' }).collect()
}

/// The parameter globals' names (`{prefix}_{name}`), the only variables outside functions that
/// the file's compiled code may have.
pub fn param_globals(file: &BrdfFile) -> Vec<String> {
    file.params.iter().map(|q| format!("{}_{}", file.prefix, q.name)).collect()
}

/// The file's user region at precision `p`: its parameter globals, then its translated code
/// under `#line` directives that name the file and its lines.
pub fn region(file: &BrdfFile, p: Precision) -> String {
    let (ft, vt) = types(p);
    let mut s = String::new();
    let _ = writeln!(s, "\n// {} (explorer::translate)", line_name(file));
    for (q, global) in file.params.iter().zip(param_globals(file)) {
        let ty = match q.kind {
            ParamKind::Float { .. } => ft,
            ParamKind::Bool { .. } => "bool",
            ParamKind::Color { .. } => vt,
        };
        let _ = writeln!(s, "{ty} {global};");
    }
    let _ = writeln!(s, "#line {} \"{}\"", file.shader_line, line_name(file));
    s.push_str(file.code(p));
    let _ = writeln!(s, "\n#line 1 \"shadelab pass\"");
    s
}

/// The confinement check's module: the region exactly as the pass has it, under a `main` that
/// calls the file's BRDF and nothing else.
pub fn check_module(file: &BrdfFile, p: Precision) -> String {
    check_module_with(file, p, F32Math::Accurate)
}

/// `check_module` with the f32 functions of `math`.
pub fn check_module_with(file: &BrdfFile, p: Precision, math: F32Math) -> String {
    let (_, vt) = types(p);
    let mut s = confined_prefix(p, true, math);
    s.push_str(&region(file, p));
    let _ = writeln!(s, "void main() {{\n    {vt} d = {vt}(0, 0, 1);\n    {vt} r = {}_BRDF(d, d, d, d, d);\n}}", file.prefix);
    s
}

/// `CVEC3 {name}(Geometry g)`: sets the file's parameters from scene constants `K{first}...`
/// (a colour takes three) and returns its BRDF at the geometry. Placed after the pass's own
/// declarations, outside the user region.
pub fn wrapper(file: &BrdfFile, name: &str, first: usize, p: Precision) -> String {
    let (ft, vt) = types(p);
    let mut sets = String::new();
    let mut k = first;
    for (q, global) in file.params.iter().zip(param_globals(file)) {
        let value = match q.kind {
            ParamKind::Float { .. } => format!("{ft}(K{k})"),
            ParamKind::Bool { .. } => format!("(K{k} != 0.0)"),
            ParamKind::Color { .. } => format!("{vt}(K{k}, K{}, K{})", k + 1, k + 2),
        };
        let _ = writeln!(sets, "    {global} = {value};");
        k += if matches!(q.kind, ParamKind::Color { .. }) { 3 } else { 1 };
    }
    format!(
        "\n// {} as {name}\nCVEC3 {name}(Geometry g) {{\n{sets}    return CVEC3({}_BRDF({vt}(g.l), {vt}(g.v), {vt}(g.n), {vt}(g.x), {vt}(g.y)));\n}}\n",
        line_name(file),
        file.prefix
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const FILE: &str = "analytic\n::begin parameters\nfloat a 0 1 .5\ncolor c .1 .2 .3\n::end parameters\n::begin shader\nconst float K = 2.0;\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return c * a * K; }\n::end shader\n";

    #[test]
    fn line_names_hold_no_quote_backslash_or_newline() {
        let f = BrdfFile::parse(FILE, Path::new("/tmp/a\"b\\c\nd<img>.brdf")).unwrap();
        assert_eq!(line_name(&f), "a_b_c_d_img_.brdf");
    }

    #[test]
    fn the_check_module_is_the_region_under_the_prefix() {
        let f = BrdfFile::parse(FILE, Path::new("t.brdf")).unwrap();
        for p in Precision::ALL {
            for math in [F32Math::Accurate, F32Math::Driver] {
                let m = check_module_with(&f, p, math);
                let region = format!("{}{}", confined_prefix(p, true, math), region(&f, p));
                assert!(m.starts_with(&region), "{p:?}");
            }
            let m = check_module(&f, p);
            assert!(m.contains(&format!("{}_BRDF(", f.prefix)));
            assert!(wrapper(&f, "explorer0", 4, p).contains(&format!("{}_a = ", f.prefix)));
        }
    }
}
