//! The precision rewrite of types, literals and functions: `float`, `vecN`, `matN` and
//! `matNxM` wherever they appear become double / dvecN / dmatN (f64) or float16_t / f16vecN /
//! f16matN (f16); float literals get `lf` / `hf` (an `f` / `F` suffix replaced), their digits
//! kept as written; at f64 the built-ins that the project implements in double are called by
//! their `_d` names (`atan` by its argument count), at f32 those glsl/math_f32.glsl replaces by
//! their `_f` names (nothing else changes at f32). Precision statements and qualifiers, which
//! do nothing in desktop GLSL and would name the wrong type, become blanks. Integer literals
//! are never touched here: integer arithmetic stays integer (f16 conversions: `convert`).

use super::decls::Decls;
use super::edits::Edit;
use super::{span, text, Precision};
use glsl_lang::ast::{self, TypeSpecifierNonArrayData as T};
use glsl_lang::visitor::{Host, Visit, Visitor};

/// The built-ins that have project double versions named `NAME_d` at f64.
const DOUBLE_FUNCS: [&str; 15] =
    ["exp", "log", "pow", "sin", "cos", "tan", "asin", "acos", "exp2", "log2", "sinh", "cosh", "tanh", "radians", "degrees"];

pub fn edits(tu: &ast::TranslationUnit, src: &str, p: Precision, decls: &Decls, out: &mut Vec<Edit>) {
    // File-scope declarations (consts) need constant initializers: a built-in there is folded
    // by the compiler, and a library function would not be constant.
    let globals =
        tu.0.iter()
            .filter_map(|d| match &**d {
                ast::ExternalDeclarationData::Declaration(d) => span(d),
                _ => None,
            })
            .collect();
    tu.visit(&mut Retyper { src, p, decls, globals, out });
}

struct Retyper<'a, 'o> {
    src: &'a str,
    p: Precision,
    decls: &'a Decls,
    /// The spans of the file-scope declarations.
    globals: Vec<(usize, usize)>,
    out: &'o mut Vec<Edit>,
}

impl Retyper<'_, '_> {
    /// `[a, b)` blanked, its line breaks kept.
    fn blank(&mut self, (a, b): (usize, usize)) {
        let spaces: String = self.src[a..b].chars().map(|c| if c == '\n' { '\n' } else { ' ' }).collect();
        self.out.push(Edit::replace(a, b, spaces));
    }

    fn float_type(&mut self, t: &ast::TypeSpecifierNonArray) {
        let (Some(at), Some(word)) = (span(t), text(self.src, t)) else { return };
        let new = match (self.p, word) {
            (Precision::F64, "float") => "double".to_string(),
            (Precision::F16, "float") => "float16_t".to_string(),
            (Precision::F64, w) if w.starts_with("vec") || w.starts_with("mat") => format!("d{w}"),
            (Precision::F16, w) if w.starts_with("vec") || w.starts_with("mat") => format!("f16{w}"),
            _ => return,
        };
        self.out.push(Edit::replace(at.0, at.1, new));
    }

    fn float_literal(&mut self, e: &ast::Expr) {
        let (Some(at), Some(lit)) = (span(e), text(self.src, e)) else { return };
        let digits = lit.strip_suffix(['f', 'F']).unwrap_or(lit);
        let suffix = if self.p == Precision::F64 { "lf" } else { "hf" };
        self.out.push(Edit::replace(at.0, at.1, format!("{digits}{suffix}")));
    }

    /// At f64, `exp(x)` -> `exp_d(x)`, `atan(y)` -> `atan_d(y)`, `atan(y, x)` -> `atan2_d(y, x)`;
    /// at f32 the same with `_f` for glsl/math_f32.glsl's functions.
    fn library_call(&mut self, f: &ast::FunIdentifier, args: usize) {
        let Some(id) = f.as_ident() else { return };
        let name = id.0.as_str();
        let (suffix, funcs): (&str, &[&str]) = match self.p {
            Precision::F64 => ("_d", &DOUBLE_FUNCS),
            Precision::F32 => ("_f", crate::models::brdf_file::f32_math::REPLACED),
            Precision::F16 => return,
        };
        let at = span(id);
        if self.decls.declares(name) || at.is_some_and(|(a, b)| self.globals.iter().any(|g| g.0 <= a && b <= g.1)) {
            return;
        }
        let new = match name {
            "atan" if args == 2 => format!("atan2{suffix}"),
            "atan" => format!("atan{suffix}"),
            n if funcs.contains(&n) && n != "atan2" => format!("{n}{suffix}"),
            _ => return,
        };
        if let Some((a, b)) = at {
            self.out.push(Edit::replace(a, b, new));
        }
    }
}

fn is_float_type(t: &T) -> bool {
    matches!(
        t,
        T::Float
            | T::Vec2
            | T::Vec3
            | T::Vec4
            | T::Mat2
            | T::Mat3
            | T::Mat4
            | T::Mat22
            | T::Mat23
            | T::Mat24
            | T::Mat32
            | T::Mat33
            | T::Mat34
            | T::Mat42
            | T::Mat43
            | T::Mat44
    )
}

impl Visitor for Retyper<'_, '_> {
    fn visit_type_specifier_non_array(&mut self, t: &ast::TypeSpecifierNonArray) -> Visit {
        if is_float_type(t) {
            self.float_type(t);
        }
        Visit::Children
    }

    fn visit_expr(&mut self, e: &ast::Expr) -> Visit {
        match &**e {
            ast::ExprData::FloatConst(_) if self.p != Precision::F32 => self.float_literal(e),
            ast::ExprData::FunCall(f, args) => self.library_call(f, args.len()),
            _ => {}
        }
        Visit::Children
    }

    fn visit_declaration(&mut self, d: &ast::Declaration) -> Visit {
        if self.p == Precision::F32 || !matches!(**d, ast::DeclarationData::Precision(..)) {
            return Visit::Children;
        }
        if let Some((a, b)) = span(d) {
            // The statement's `;`, if the span stops before it.
            let rest = &self.src[b..];
            let semi = rest.trim_start().starts_with(';').then(|| b + rest.find(';').unwrap_or(0) + 1);
            self.blank((a, semi.unwrap_or(b)));
        }
        Visit::Parent
    }

    fn visit_precision_qualifier(&mut self, q: &ast::PrecisionQualifier) -> Visit {
        if self.p == Precision::F32 {
            return Visit::Parent;
        }
        if let Some(at) = span(q) {
            self.blank(at);
        }
        Visit::Parent
    }
}
