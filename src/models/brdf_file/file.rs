//! BRDF Explorer's `.brdf` files (format: ../shared/brdf-explorer/README.md): the kind line,
//! the parameter block and the GLSL shader block, with the line each starts on.
use crate::base::precision::Precision;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// One parameter line.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamKind {
    /// `float NAME MIN MAX DEFAULT`: a slider.
    Float { min: f64, max: f64, default: f64 },
    /// `bool NAME DEFAULT`.
    Bool { default: bool },
    /// `color NAME R G B`.
    Color { default: [f64; 3] },
}

#[derive(Clone, Debug, PartialEq)]
pub struct FileParam {
    pub name: String,
    pub kind: ParamKind,
    /// The line of the file that declares it.
    pub line: usize,
}

#[derive(Clone, Debug)]
pub struct BrdfFile {
    pub path: PathBuf,
    /// The first line: "analytic" for all 40 of BRDF Explorer's files.
    pub kind: String,
    pub params: Vec<FileParam>,
    /// The GLSL between `::begin shader` and `::end shader`, and the file line of its first line.
    pub shader: String,
    pub shader_line: usize,
    /// `brdf` and 8 hex digits of the file's hash: the prefix of every name it declares in a
    /// shader (two files' helpers never meet, and the pass's names are never theirs).
    pub prefix: String,
    /// The shader translated to f16, f32 and f64 (Precision::ALL's order), checked at parse.
    code: [String; 3],
}

/// The largest `.brdf` file read (BRDF Explorer's are under 8 KiB).
pub const MAX_BRDF_BYTES: u64 = 1 << 20;

impl BrdfFile {
    pub fn load(path: &Path) -> Result<BrdfFile> {
        let text = crate::base::fsutil::read_input_text(path, MAX_BRDF_BYTES).map_err(|e| Error::io(path, e))?;
        BrdfFile::parse(&text, path)
    }

    /// Parses the text of a `.brdf` file; `path` names it in messages.
    pub fn parse(text: &str, path: &Path) -> Result<BrdfFile> {
        let err = |line: usize, message: String| Error::Scene { file: path.to_path_buf(), line, col: 1, message };
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
        let kind = kind_line(&mut lines, &err)?;
        let mut params = Vec::new();
        let mut shader: Option<(String, usize)> = None;
        let mut seen_params = false;
        while let Some((n, l)) = lines.next() {
            let t = l.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            match t {
                "::begin parameters" => {
                    if seen_params {
                        return Err(err(n, "a second ::begin parameters block".into()));
                    }
                    seen_params = true;
                    parameter_block(&mut lines, n, &mut params, &err)?;
                }
                "::begin shader" => {
                    if shader.is_some() {
                        return Err(err(n, "a second ::begin shader block".into()));
                    }
                    shader = Some(shader_block(&mut lines, n, &err)?);
                }
                other => return Err(err(n, format!("unexpected line \"{other}\" outside the parameter and shader blocks"))),
            }
        }
        let Some((shader, shader_line)) = shader else { return Err(err(1, "no ::begin shader block".into())) };
        let (prefix, code) = translate_all(&shader, shader_line, &params, path)?;
        Ok(BrdfFile { path: path.to_path_buf(), kind, params, shader, shader_line, prefix, code })
    }

    /// The shader translated to precision `p`.
    pub fn code(&self, p: Precision) -> &str {
        &self.code[Precision::ALL.iter().position(|&q| q == p).unwrap_or(1)]
    }

    /// The file name without its folder, for labels.
    pub fn name(&self) -> String {
        self.path.file_name().map_or_else(|| self.path.display().to_string(), |n| n.to_string_lossy().into_owned())
    }
}

/// The lines of a file, numbered from 1.
type Lines<'a> = dyn Iterator<Item = (usize, &'a str)> + 'a;
/// An error at a line of the file.
type LineError<'a> = dyn Fn(usize, String) -> Error + 'a;

/// The kind line, the first that is neither blank nor a comment: "analytic".
fn kind_line(lines: &mut Lines, err: &LineError) -> Result<String> {
    loop {
        match lines.next() {
            None => return Err(err(1, "empty file: expected the kind line (\"analytic\")".into())),
            Some((_, l)) if l.trim().is_empty() || l.trim_start().starts_with('#') => continue,
            Some((n, l)) => {
                let k = l.trim();
                if k != "analytic" {
                    // The line is not echoed: the file may be anything (a `file =` naming /etc/shadow).
                    return Err(err(
                        n,
                        "unsupported BRDF kind: the first line must be \"analytic\" (shadelab reads BRDF Explorer's analytic .brdf files)"
                            .into(),
                    ));
                }
                return Ok(k.to_string());
            }
        }
    }
}

/// The parameter lines after `::begin parameters` (on line `begin`), up to `::end parameters`.
fn parameter_block(lines: &mut Lines, begin: usize, params: &mut Vec<FileParam>, err: &LineError) -> Result<()> {
    loop {
        let Some((n, l)) = lines.next() else { return Err(err(begin, "::begin parameters without ::end parameters".into())) };
        let t = l.trim();
        if t == "::end parameters" {
            return Ok(());
        }
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        if t.starts_with("::") {
            return Err(err(n, format!("expected ::end parameters before \"{t}\"")));
        }
        let p = parse_param(t).map_err(|m| err(n, m))?;
        if params.iter().any(|q: &FileParam| q.name == p.0) {
            return Err(err(n, format!("parameter `{}` declared twice", p.0)));
        }
        if params.len() == crate::models::limits::MAX_FILE_PARAMS {
            let most = crate::models::limits::MAX_FILE_PARAMS;
            let why = "the shader takes each as a specialization constant";
            return Err(err(
                n,
                format!("more than {most} parameters: {why}; keep the file to {most} (BRDF Explorer's own have at most 18)"),
            ));
        }
        params.push(FileParam { name: p.0, kind: p.1, line: n });
    }
}

/// The GLSL after `::begin shader` (on line `begin`), up to `::end shader`, and the line it
/// starts on.
fn shader_block(lines: &mut Lines, begin: usize, err: &LineError) -> Result<(String, usize)> {
    let mut body = String::new();
    loop {
        let Some((_, l)) = lines.next() else { return Err(err(begin, "::begin shader without ::end shader".into())) };
        if l.trim() == "::end shader" {
            return Ok((body, begin + 1));
        }
        body.push_str(l);
        body.push('\n');
    }
}

/// The file's name prefix and its shader translated at f16, f32 and f64 (Precision::ALL's
/// order); a translation error names the file's line.
fn translate_all(shader: &str, shader_line: usize, params: &[FileParam], path: &Path) -> Result<(String, [String; 3])> {
    use super::glsl_ast::{self, ParamType};
    let typed: Vec<(&str, ParamType)> = params
        .iter()
        .map(|p| {
            let t = match p.kind {
                ParamKind::Float { .. } => ParamType::Float,
                ParamKind::Bool { .. } => ParamType::Bool,
                ParamKind::Color { .. } => ParamType::Color,
            };
            (p.name.as_str(), t)
        })
        .collect();
    let mut fields: Vec<&[u8]> = vec![shader.as_bytes()];
    fields.extend(typed.iter().map(|(n, _)| n.as_bytes()));
    let prefix = format!("brdf{}", &crate::base::cache::key_of(&fields)[..8]);
    let translate = |p: Precision| {
        let at = match p {
            Precision::F16 => glsl_ast::Precision::F16,
            Precision::F32 => glsl_ast::Precision::F32,
            Precision::F64 => glsl_ast::Precision::F64,
        };
        glsl_ast::translate(shader, &typed, &prefix, at).map_err(|e| Error::Scene {
            file: path.to_path_buf(),
            line: shader_line + e.line.max(1) - 1,
            col: e.col,
            message: e.message,
        })
    };
    let code = [translate(Precision::F16)?, translate(Precision::F32)?, translate(Precision::F64)?];
    Ok((prefix, code))
}

/// `float NAME MIN MAX DEFAULT`, `bool NAME DEFAULT` or `color NAME R G B`.
fn parse_param(t: &str) -> std::result::Result<(String, ParamKind), String> {
    let w: Vec<&str> = t.split_whitespace().collect();
    let num = |s: &str| s.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| format!("`{s}` is not a finite number"));
    let name = |s: &str| {
        if s.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_') && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            Ok(s.to_string())
        } else {
            Err(format!("`{s}` is not a GLSL identifier"))
        }
    };
    match (w.first().copied(), w.len()) {
        (Some("float"), 5) => {
            let (min, max, default) = (num(w[2])?, num(w[3])?, num(w[4])?);
            if min > max {
                return Err(format!("float {}: min {min} above max {max}", w[1]));
            }
            Ok((name(w[1])?, ParamKind::Float { min, max, default }))
        }
        (Some("bool"), 3) => {
            let default = match w[2] {
                "0" | "false" => false,
                "1" | "true" => true,
                other => return Err(format!("bool {}: default `{other}` is not 0 or 1", w[1])),
            };
            Ok((name(w[1])?, ParamKind::Bool { default }))
        }
        (Some("color"), 5) => Ok((name(w[1])?, ParamKind::Color { default: [num(w[2])?, num(w[3])?, num(w[4])?] })),
        (Some(k @ ("float" | "bool" | "color")), n) => {
            let want = if k == "bool" {
                "bool NAME DEFAULT"
            } else if k == "float" {
                "float NAME MIN MAX DEFAULT"
            } else {
                "color NAME R G B"
            };
            Err(format!("expected `{want}`, got {n} fields"))
        }
        _ => Err(format!("unknown parameter line \"{t}\" (expected float, bool or color)")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "analytic\n# c\n::begin parameters\nfloat a 0 1 .5\nbool b 1\ncolor c .1 .2 .3\n::end parameters\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(a); }\n::end shader\n";

    #[test]
    fn a_good_file_parses_with_its_lines() {
        let f = BrdfFile::parse(GOOD, Path::new("t.brdf")).unwrap();
        assert_eq!(f.params.len(), 3);
        assert_eq!(f.params[0], FileParam { name: "a".into(), kind: ParamKind::Float { min: 0.0, max: 1.0, default: 0.5 }, line: 4 });
        assert_eq!(f.params[1].kind, ParamKind::Bool { default: true });
        assert_eq!(f.params[2].kind, ParamKind::Color { default: [0.1, 0.2, 0.3] });
        assert_eq!(f.shader_line, 9);
        assert!(f.shader.starts_with("vec3 BRDF"));
    }

    #[test]
    fn bad_files_name_the_line() {
        for (text, line, needle) in [
            (GOOD.replace("analytic", "measured"), 1, "unsupported BRDF kind"),
            (GOOD.replace("float a 0 1 .5", "float a 0 1"), 4, "float NAME MIN MAX DEFAULT"),
            (GOOD.replace("float a 0 1 .5", "float a 0 x .5"), 4, "`x` is not a finite number"),
            (GOOD.replace("bool b 1", "bool b 2"), 5, "not 0 or 1"),
            (GOOD.replace("bool b 1", "vec2 b 1"), 5, "unknown parameter line"),
            (GOOD.replace("color c", "float a 0 1 .5\ncolor c"), 6, "declared twice"),
            (GOOD.replace("::end shader\n", ""), 8, "without ::end shader"),
            (GOOD.replace("::end parameters\n", ""), 7, "expected ::end parameters"),
            ("analytic\n".to_string(), 1, "no ::begin shader"),
        ] {
            let e = BrdfFile::parse(&text, Path::new("t.brdf")).unwrap_err().to_string();
            assert!(e.starts_with(&format!("t.brdf:{line}:")) && e.contains(needle), "{e}");
        }
    }
}
