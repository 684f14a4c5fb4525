//! A `.brdf` file's GLSL made into a function of the generated shader at one precision: its
//! float types and literals promoted (f16: float16_t and `hf`; f64: double and `lf`, with the
//! project's double exp, log, pow, trigonometry), its top-level names made unique to this use,
//! its parameters bound to the scene's constants, and `#line` directives so that glslang's
//! messages name the `.brdf` file and its line.
use super::file::{BrdfFile, ParamKind};
use crate::precision::Precision;
use regex::Regex;
use std::fmt::Write;
use std::sync::OnceLock;

/// Comments removed (newlines kept, so that lines still match the file).
pub fn strip_comments(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            i += 2;
            while i < b.len() && !(b[i] == b'*' && b.get(i + 1) == Some(&b'/')) {
                if b[i] == b'\n' {
                    out.push('\n');
                }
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

/// The names the snippet declares at file scope (functions and globals).
pub fn top_level_names(code: &str) -> Vec<String> {
    static DECL: OnceLock<Regex> = OnceLock::new();
    let decl = DECL.get_or_init(|| {
        Regex::new(r"(?:^|[;}\s])(?:const\s+)?(?:float|double|int|uint|bool|[dbiu]?vec[234]|mat[234]|void)\s+([A-Za-z_]\w*)\s*[(=;\[]")
            .unwrap()
    });
    let mut depth = 0i32;
    let mut top = String::new();
    for c in code.chars() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                top.push(';');
                continue;
            }
            _ => {}
        }
        if depth == 0 && c != '{' {
            top.push(c);
        }
    }
    let mut names: Vec<String> = Vec::new();
    for c in decl.captures_iter(&top) {
        let n = c[1].to_string();
        if !names.contains(&n) {
            names.push(n);
        }
    }
    names
}

/// The snippet's float types and literals in `p`'s types.
pub fn promote(code: &str, p: Precision) -> String {
    if p == Precision::F32 {
        return code.to_string();
    }
    static TYPES: OnceLock<Regex> = OnceLock::new();
    static LIT: OnceLock<Regex> = OnceLock::new();
    static FUNCS: OnceLock<Regex> = OnceLock::new();
    let types = TYPES.get_or_init(|| Regex::new(r"\b(float|vec[234]|mat[234])\b").unwrap());
    let lit = LIT
        .get_or_init(|| Regex::new(r"(^|[^\w.])(\d+\.\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+|\d+)([fFuU]?)").unwrap());
    let f64 = p == Precision::F64;
    let code = types.replace_all(code, |c: &regex::Captures| {
        let t = &c[1];
        match (f64, t) {
            (true, "float") => "double".to_string(),
            (true, _) => format!("d{t}"),
            (false, "float") => "float16_t".to_string(),
            (false, _) => format!("f16{t}"),
        }
    });
    let code = lit.replace_all(&code, |c: &regex::Captures| {
        let (pre, num, suffix) = (&c[1], &c[2], &c[3]);
        let is_float = num.contains(['.', 'e', 'E']) || suffix.eq_ignore_ascii_case("f");
        if suffix.eq_ignore_ascii_case("u") {
            return format!("{pre}{num}{suffix}");
        }
        match (is_float, f64) {
            (true, true) => format!("{pre}{num}lf"),
            (true, false) => format!("{pre}{num}hf"),
            // f16 has no implicit int -> float16_t conversion: integers are float literals
            // there, but array indices.
            (false, false) if pre != "[" => format!("{pre}{num}.0hf"),
            _ => format!("{pre}{num}"),
        }
    });
    if !f64 {
        return code.into_owned();
    }
    let funcs =
        FUNCS.get_or_init(|| Regex::new(r"\b(exp|log|pow|sin|cos|tan|asin|acos|exp2|log2|sinh|cosh|tanh|radians|degrees)\s*\(").unwrap());
    let code = funcs.replace_all(&code, "${1}_d(");
    rename_atan(&code)
}

/// atan(y_over_x) -> atan_d, atan(y, x) -> atan2_d (GLSL's two forms share a name).
fn rename_atan(code: &str) -> String {
    let mut out = String::with_capacity(code.len());
    let mut rest = code;
    while let Some(i) = rest.find("atan") {
        let before_ok = i == 0 || !rest[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_');
        let after = &rest[i + 4..];
        let open = after.trim_start();
        if !before_ok || !open.starts_with('(') || after.starts_with(|c: char| c.is_alphanumeric() || c == '_') {
            out.push_str(&rest[..i + 4]);
            rest = after;
            continue;
        }
        // Count the top-level commas of the call.
        let args = &open[1..];
        let (mut depth, mut commas) = (0, 0);
        for c in args.chars() {
            match c {
                '(' => depth += 1,
                ')' if depth == 0 => break,
                ')' => depth -= 1,
                ',' if depth == 0 => commas += 1,
                _ => {}
            }
        }
        out.push_str(&rest[..i]);
        out.push_str(if commas == 0 { "atan_d" } else { "atan2_d" });
        rest = after;
    }
    out.push_str(rest);
    out
}

/// GLSL type names of a precision: (scalar, vec3).
pub fn types(p: Precision) -> (&'static str, &'static str) {
    match p {
        Precision::F64 => ("double", "dvec3"),
        Precision::F16 => ("float16_t", "f16vec3"),
        Precision::F32 => ("float", "vec3"),
    }
}

/// The GLSL that defines `CVEC3 {name}(Geometry g)` from `file` at precision `p`, its k-th
/// parameter value being scene constant `K{first + k}` (colours take three).
pub fn function(file: &BrdfFile, name: &str, first: usize, p: Precision) -> String {
    let (ft, vt) = types(p);
    let code = strip_comments(&file.shader);
    let names = top_level_names(&code);
    let mut s = String::new();
    let _ = writeln!(s, "\n// {} as {name} (explorer::translate).", file.name());
    // Parameters are globals under the function's prefix (a file's helper may take a
    // parameter of the same name, which shadows it as BRDF Explorer's uniform would be), set
    // from the scene constants by the wrapper below.
    let mut k = first;
    let mut sets = String::new();
    for param in &file.params {
        let n = &param.name;
        let (ty, value) = match &param.kind {
            ParamKind::Float { .. } => (ft.to_string(), format!("{ft}(K{k})")),
            ParamKind::Bool { .. } => ("bool".to_string(), format!("(K{k} != 0.0)")),
            ParamKind::Color { .. } => (vt.to_string(), format!("{vt}(K{k}, K{}, K{})", k + 1, k + 2)),
        };
        let _ = writeln!(s, "{ty} {name}_{n};");
        let _ = writeln!(sets, "    {name}_{n} = {value};");
        k += if matches!(param.kind, ParamKind::Color { .. }) { 3 } else { 1 };
    }
    for n in names.iter().chain(file.params.iter().map(|p| &p.name)) {
        let _ = writeln!(s, "#define {n} {name}_{n}");
    }
    let _ = writeln!(s, "#line {} \"{}\"", file.shader_line, file.name());
    s.push_str(&promote(&code, p));
    let _ = writeln!(s, "\n#line 1 \"explorer wrapper of {}\"", file.name());
    for n in names.iter().chain(file.params.iter().map(|p| &p.name)) {
        let _ = writeln!(s, "#undef {n}");
    }
    let _ = writeln!(
        s,
        "CVEC3 {name}(Geometry g) {{\n{sets}    return CVEC3({name}_BRDF({vt}(g.l), {vt}(g.v), {vt}(g.n), {vt}(g.x), {vt}(g.y)));\n}}"
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_types_and_functions_are_promoted() {
        let src = "float f(vec3 v) { return 2*pow(v[0], 2.2) + atan(v.y, v.x) + atan(.5) + 1e-3 + 3.0f; }";
        let d = promote(src, Precision::F64);
        assert_eq!(d, "double f(dvec3 v) { return 2*pow_d(v[0], 2.2lf) + atan2_d(v.y, v.x) + atan_d(.5lf) + 1e-3lf + 3.0lf; }");
        let h = promote(src, Precision::F16);
        assert_eq!(h, "float16_t f(f16vec3 v) { return 2.0hf*pow(v[0], 2.2hf) + atan(v.y, v.x) + atan(.5hf) + 1e-3hf + 3.0hf; }");
    }

    #[test]
    fn top_level_names_skip_locals() {
        let code = "const float PI = 3.14;\nfloat sqr(float x) { float y = x; return y*y; }\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { vec3 H = L; return H; }";
        assert_eq!(top_level_names(code), ["PI", "sqr", "BRDF"]);
    }

    #[test]
    fn comments_go_and_lines_stay() {
        assert_eq!(strip_comments("a // x\nb /* y\nz */ c"), "a \nb \n c");
    }
}
