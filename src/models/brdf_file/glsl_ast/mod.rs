//! A BRDF Explorer `.brdf` file's GLSL shader block translated, on its syntax tree
//! (glsl-lang), into code for shadelab's generated compute shader at one precision.
//!
//! The file is untrusted user code. The translation:
//! 1. refuses preprocessor directives and text over the compile budget ([`limits`]) before
//!    parsing, so that the parser and the passes over the tree cannot run out of stack;
//! 2. parses it (syntax errors carry line and column);
//! 3. confines it ([`check`]): at file scope only functions, `const` declarations with an
//!    initializer, struct definitions and precision statements; no storage qualifier on a local
//!    other than `const`, no layout, no `gl_` names, no barriers, atomics, images, textures,
//!    subgroup operations, `discard`; a `vec3 BRDF(vec3, vec3, vec3, vec3, vec3)` function;
//!    assignments only to the function's own locals and parameters ([`convert`]);
//! 4. renames every top-level name it declares and every parameter to `{prefix}_{name}`
//!    ([`rename`]), never a field selection nor a struct field;
//! 5. rewrites float types and literals to the precision, and at f64 the functions that have
//!    project double versions ([`retype`]); at f16 inserts the int -> float16_t conversions that
//!    GLSL makes implicitly at f32 ([`convert`], with the type inference of [`types`]);
//! 6. applies all that as edits on the original text ([`edits`]), so that every line's code
//!    stays on its line and glslang's line numbers still point into the file.

mod check;
mod convert;
mod decls;
mod edits;
mod limits;
mod rename;
mod retype;
mod types;

#[cfg(test)]
mod compile_tests;
#[cfg(test)]
mod eval_tests;
#[cfg(test)]
mod tests;

use glsl_lang::ast::{self, Node, NodeContent};
use glsl_lang::parse::DefaultParse;

pub use limits::{MAX_BYTES, MAX_LINES, MAX_NESTING, MAX_STATEMENT_TOKENS};

/// The precision the generated shader computes at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Precision {
    F16,
    F32,
    F64,
}

/// The type of one of the file's parameters (its `::begin parameters` line).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ParamType {
    /// `float NAME MIN MAX DEFAULT`: a float of the precision.
    Float,
    /// `bool NAME DEFAULT`: a bool.
    Bool,
    /// `color NAME R G B`: a vec3 of the precision.
    Color,
}

/// Where and why the shader text was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SourceError {
    /// 1-based line within the shader text.
    pub line: usize,
    /// 1-based column (in characters) within that line.
    pub col: usize,
    pub message: String,
}

impl SourceError {
    pub fn new(line: usize, col: usize, message: String) -> SourceError {
        SourceError { line, col, message }
    }

    /// An error at byte `offset` of `src`.
    pub(crate) fn at(src: &str, offset: usize, message: String) -> SourceError {
        let offset = floor_char_boundary(src, offset.min(src.len()));
        let before = &src[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        SourceError { line, col: src[line_start..offset].chars().count() + 1, message }
    }
}

impl std::fmt::Display for SourceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.col, self.message)
    }
}

impl std::error::Error for SourceError {}

/// The stack of the thread that parses, walks and drops the tree (all recursive). The budget of
/// [`limits`] bounds the tree's depth: expressions by the tokens of one statement, nesting by
/// 64 brackets; what remains is statements nested without braces (`else if(a);` chains), at
/// most about 6,000 deep in 64 KiB, which a debug build handles in about 24 MiB (tests:
/// deep_trees).
/// It is reserved, not committed: only the pages a deep tree touches are used.
const STACK_BYTES: usize = 64 << 20;

/// `shader` (a `.brdf` file's shader block) translated for precision `p`: its top-level names
/// and the parameters `params` renamed `{prefix}_{name}`, its float types and literals in
/// `p`'s types. The result has exactly as many lines as `shader`, each original line's code on
/// the same line.
pub fn translate(shader: &str, params: &[(&str, ParamType)], prefix: &str, p: Precision) -> Result<String, SourceError> {
    limits::check(shader)?;
    check_prefix(prefix)?;
    let run = || translate_parsed(shader, params, prefix, p);
    std::thread::scope(|s| {
        let worker = std::thread::Builder::new().name("brdf-translate".into()).stack_size(STACK_BYTES).spawn_scoped(s, run);
        match worker {
            Ok(handle) => handle.join().unwrap_or_else(|_| Err(SourceError::new(1, 1, "internal error: the translation failed".into()))),
            Err(e) => Err(SourceError::new(1, 1, format!("internal error: could not start the translation thread ({e})"))),
        }
    })
}

fn check_prefix(prefix: &str) -> Result<(), SourceError> {
    let ok = prefix.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && prefix.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !prefix.starts_with("gl_");
    if ok {
        Ok(())
    } else {
        Err(SourceError::new(1, 1, format!("internal error: \"{prefix}\" is not a usable name prefix")))
    }
}

fn translate_parsed(shader: &str, params: &[(&str, ParamType)], prefix: &str, p: Precision) -> Result<String, SourceError> {
    let tu = parse(shader)?;
    let decls = decls::collect(&tu, shader)?;
    check::check(&tu, shader, &decls)?;
    let mut edits = check::implicit_consts(&tu);
    let mut names = decls.names.clone();
    names.extend(params.iter().map(|(n, _)| n.to_string()));
    rename::edits(&tu, &names, prefix, &mut edits);
    retype::edits(&tu, shader, p, &decls, &mut edits);
    convert::edits(&tu, shader, &decls, params, p, &mut edits)?;
    let out = edits::apply(shader, edits).map_err(|m| SourceError::new(1, 1, m))?;
    if out.matches('\n').count() != shader.matches('\n').count() {
        return Err(SourceError::new(1, 1, "internal error: the translation moved lines".into()));
    }
    Ok(out)
}

/// The syntax tree of `src`, or the first syntax error.
fn parse(src: &str) -> Result<ast::TranslationUnit, SourceError> {
    let opts = glsl_lang::parse::ParseOptions { default_version: 450, ..Default::default() };
    match ast::TranslationUnit::parse_with_options(src, &opts) {
        Ok((tu, _, _)) => Ok(tu),
        Err(e) => {
            let offset = usize::from(e.pos().start());
            Err(SourceError::at(src, offset, syntax_message(&e.inner().to_string())))
        }
    }
}

/// glsl-lang's message, without its list of expected tokens when that runs long.
fn syntax_message(m: &str) -> String {
    let m = match m.split_once(", expected ") {
        Some((head, list)) if list.matches(", ").count() >= 6 => head,
        _ => m,
    };
    format!("syntax error: {m}")
}

/// The byte range of a node.
pub(crate) fn span<T: NodeContent>(n: &Node<T>) -> Option<(usize, usize)> {
    n.span.map(|s| (usize::from(s.range().start()), usize::from(s.range().end())))
}

/// The source text of a node.
pub(crate) fn text<'a, T: NodeContent>(src: &'a str, n: &Node<T>) -> Option<&'a str> {
    span(n).and_then(|(a, b)| src.get(a..b))
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}
