//! An f32 emulation of a BRDF Explorer `.brdf` file, independent of the library's translation:
//! an interpreter of the file's GLSL (parsed with glsl-lang) that evaluates
//! `vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)` with every arithmetic operation one
//! Rust f32 operation in the file's order, and the elementary functions correctly rounded.
//! The file's parameters are uniforms at their defaults. What it does not support is an error
//! that names the construct.
mod builtins;
mod exec;
mod expr;
mod value;

use glsl_lang::ast;
use glsl_lang::parse::DefaultParse;
use std::collections::HashMap;
pub use value::Value;
use value::{Ty, R};

/// A parsed file: its shader's syntax tree and its parameters at their defaults.
pub struct Program {
    tu: ast::TranslationUnit,
    params: Vec<(String, Value)>,
}

/// The interpreter's state over one program: its functions, its globals (parameters and
/// file-scope variables, evaluated once), and the current function's locals, innermost last.
pub struct Interp<'a> {
    functions: HashMap<&'a str, Vec<&'a ast::FunctionDefinition>>,
    globals: HashMap<&'a str, Value>,
    vars: Vec<(&'a str, Ty, Value)>,
    depth: usize,
}

/// The lines between `::begin NAME` and `::end NAME`.
fn block<'t>(text: &'t str, name: &str) -> R<Vec<&'t str>> {
    let mut lines = text.lines().skip_while(|l| l.trim() != format!("::begin {name}"));
    if lines.next().is_none() {
        return Err(format!("no ::begin {name}"));
    }
    Ok(lines.take_while(|l| l.trim() != format!("::end {name}")).collect())
}

/// `float NAME MIN MAX DEFAULT`, `bool NAME DEFAULT`, `color NAME R G B`: (name, default).
fn parameter(line: &str) -> R<(String, Value)> {
    let w: Vec<&str> = line.split_whitespace().collect();
    let num = |s: &str| s.parse::<f64>().map(|x| x as f32).map_err(|_| format!("parameter line {line:?}"));
    Ok(match (w[0], w.len()) {
        ("float", 5) => (w[1].to_string(), Value::Float(num(w[4])?)),
        ("bool", 3) => (w[1].to_string(), Value::Bool(w[2] == "1")),
        ("color", 5) => (w[1].to_string(), Value::vec(&[num(w[2])?, num(w[3])?, num(w[4])?])),
        _ => return Err(format!("parameter line {line:?}")),
    })
}

impl Program {
    /// The program of a `.brdf` file's text.
    pub fn parse(text: &str) -> R<Program> {
        let mut params = Vec::new();
        if text.lines().any(|l| l.trim() == "::begin parameters") {
            for l in block(text, "parameters")? {
                let t = l.trim();
                if !t.is_empty() && !t.starts_with('#') {
                    params.push(parameter(t)?);
                }
            }
        }
        let mut shader = block(text, "shader")?.join("\n");
        shader.push('\n');
        let opts = glsl_lang::parse::ParseOptions { default_version: 450, ..Default::default() };
        let (tu, _, _) = ast::TranslationUnit::parse_with_options(&shader, &opts).map_err(|e| format!("syntax: {e}"))?;
        Ok(Program { tu, params })
    }

    /// The interpreter, the file-scope declarations evaluated.
    pub fn interp(&self) -> R<Interp<'_>> {
        let mut it = Interp { functions: HashMap::new(), globals: HashMap::new(), vars: Vec::new(), depth: 0 };
        for (n, v) in &self.params {
            it.globals.insert(n.as_str(), *v);
        }
        for d in &self.tu.0 {
            match &d.content {
                ast::ExternalDeclarationData::FunctionDefinition(f) => {
                    it.functions.entry(f.prototype.name.as_str()).or_default().push(f);
                }
                ast::ExternalDeclarationData::Declaration(d) => {
                    // A file-scope variable: declared as a local, then kept as a global.
                    it.declaration(d)?;
                    for (n, _, v) in it.vars.drain(..) {
                        it.globals.insert(n, v);
                    }
                }
                ast::ExternalDeclarationData::Preprocessor(_) => return Err("preprocessor directives".into()),
            }
        }
        Ok(it)
    }
}

impl Interp<'_> {
    /// BRDF(L, V, N, X, Y): the three channels.
    pub fn brdf(&mut self, l: [f32; 3], v: [f32; 3], n: [f32; 3], x: [f32; 3], y: [f32; 3]) -> R<[f32; 3]> {
        let args: Vec<Value> = [l, v, n, x, y].iter().map(|c| Value::vec(c)).collect();
        let Some(&f) = self.functions.get("BRDF").and_then(|d| d.first()) else { return Err("no BRDF function".into()) };
        self.vars.clear();
        self.depth = 0;
        match self.call_user(f, &[], args)? {
            Value::Vec(3, c) => Ok([c[0], c[1], c[2]]),
            v => Err(format!("BRDF returned a {:?}", v.ty())),
        }
    }
}
