//! Confinement on the syntax tree: what a `.brdf` shader may declare and call, refused with the
//! line and a message naming what is refused. (shadelab also checks the compiled SPIR-V; this
//! layer is about clear messages.)

use super::decls::{self, Decls};
use super::edits::Edit;
use super::types::{Base, Ty};
use super::{limits, span, text, SourceError};
use glsl_lang::ast::{self, DeclarationData as D, ExternalDeclarationData as X, StorageQualifierData as S};
use glsl_lang::ast::{NodeContent, TypeQualifierSpecData as Q};
use glsl_lang::visitor::{Host, Visit, Visitor};

const FILE_SCOPE: &str = "at file scope a .brdf shader may only define functions, const values with an initializer and structs";

pub fn check(tu: &ast::TranslationUnit, src: &str, decls: &Decls) -> Result<(), SourceError> {
    for ed in &tu.0 {
        let mut c = Checker { src, decls, err: None };
        match &**ed {
            X::Preprocessor(_) => c.refuse(ed, limits::PREPROCESSOR.into()),
            X::Declaration(d) => c.global(d),
            X::FunctionDefinition(_) => {}
        }
        if c.err.is_none() {
            ed.visit(&mut c);
        }
        if let Some(e) = c.err {
            return Err(e);
        }
    }
    brdf(tu, src)
}

/// `const ` before each unqualified file-scope variable (all have initializers, checked above):
/// a .brdf shader's globals are constants (assigning one is refused by the write check).
pub fn implicit_consts(tu: &ast::TranslationUnit) -> Vec<Edit> {
    let mut out = Vec::new();
    for ed in &tu.0 {
        let X::Declaration(d) = &**ed else { continue };
        let D::InitDeclaratorList(l) = &**d else { continue };
        if l.head.name.is_some() && l.head.ty.qualifier.is_none() {
            out.extend(span(&l.head.ty).map(|(a, _)| Edit::insert(a, "const ")));
        }
    }
    out
}

/// There is a `vec3 BRDF(vec3, vec3, vec3, vec3, vec3)` definition.
fn brdf(tu: &ast::TranslationUnit, src: &str) -> Result<(), SourceError> {
    let vec3 = Ty::Vec(Base::Float, 3);
    let mut wrong = None;
    for ed in &tu.0 {
        if let X::FunctionDefinition(f) = &**ed {
            let p = &f.prototype;
            if p.name.0 != "BRDF" {
                continue;
            }
            if Ty::of(&p.ty.ty) == vec3 && decls::params(p) == vec![vec3.clone(); 5] {
                return Ok(());
            }
            wrong = wrong.or(span(&p.name));
        }
    }
    let sig = "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)";
    Err(match wrong {
        Some((at, _)) => SourceError::at(src, at, format!("BRDF must be defined as `{sig}`")),
        None => SourceError::new(1, 1, format!("the shader defines no `{sig}` function")),
    })
}

struct Checker<'a> {
    src: &'a str,
    decls: &'a Decls,
    err: Option<SourceError>,
}

impl Checker<'_> {
    fn refuse<T: NodeContent>(&mut self, n: &ast::Node<T>, message: String) {
        if self.err.is_none() {
            let at = span(n).map_or(0, |s| s.0);
            self.err = Some(SourceError::at(self.src, at, message));
        }
    }

    fn quote<T: NodeContent>(&self, n: &ast::Node<T>) -> String {
        text(self.src, n).unwrap_or("?").split_whitespace().collect::<Vec<_>>().join(" ")
    }

    /// A file-scope declaration: prototypes, precision statements, struct definitions and
    /// initialized consts only.
    fn global(&mut self, d: &ast::Declaration) {
        match &**d {
            D::FunctionPrototype(_) | D::Precision(..) => {}
            D::Block(b) => self.refuse(d, format!("interface block `{}` is not accepted: {FILE_SCOPE}", b.name.0)),
            D::Invariant(_) => self.refuse(d, format!("`invariant` is not accepted: {FILE_SCOPE}")),
            D::TypeOnly(_) => self.refuse(d, format!("`{}` is not accepted: {FILE_SCOPE}", self.quote(d))),
            D::InitDeclaratorList(l) => self.global_list(l),
        }
    }

    fn global_list(&mut self, l: &ast::InitDeclaratorList) {
        let head = &l.head;
        let Some(name) = &head.name else {
            let is_struct = matches!(*head.ty.ty.ty, ast::TypeSpecifierNonArrayData::Struct(_));
            if !is_struct || head.ty.qualifier.is_some() {
                self.refuse(l, format!("`{}` is not accepted: {FILE_SCOPE}", self.quote(l)));
            }
            return;
        };
        let quals = head.ty.qualifier.as_ref().map_or(&[][..], |q| &q.qualifiers[..]);
        for q in quals {
            match &**q {
                Q::Storage(s) if **s == S::Const => {}
                Q::Precision(_) => {}
                Q::Storage(_) | Q::Interpolation(_) | Q::Invariant | Q::Precise | Q::Layout(_) => {
                    let what = self.quote(q);
                    return self.refuse(q, format!("`{what}` variable `{}` is not accepted: {FILE_SCOPE}", name.0));
                }
            }
        }
        // An unqualified global with an initializer (g_schlick.brdf's `float PI = 3.14...;`)
        // is read as a const: `implicit_consts` makes it one.
        let is_const = quals.iter().any(|q| matches!(&**q, Q::Storage(s) if **s == S::Const));
        let what = if is_const { "const" } else { "global" };
        if !is_const && !quals.is_empty() {
            let msg =
                format!("global variable `{}` is not accepted: {FILE_SCOPE} (make it a const with an initializer, or a local)", name.0);
            return self.refuse(name, msg);
        }
        let uninitialized = std::iter::once((name, &head.initializer)).chain(l.tail.iter().map(|t| (&t.ident.ident, &t.initializer)));
        for (n, init) in uninitialized {
            if init.is_none() {
                let msg = format!("{what} `{}` needs an initializer: {FILE_SCOPE}", n.0);
                return self.refuse(n, msg);
            }
        }
    }

    /// Qualifiers allowed by `ok` (precision qualifiers always are).
    fn qualifiers(&mut self, q: &Option<ast::TypeQualifier>, what: &str, ok: fn(&S) -> bool) {
        let Some(q) = q else { return };
        for spec in &q.qualifiers {
            let fine = match &**spec {
                Q::Storage(s) => ok(s),
                Q::Precision(_) => true,
                Q::Layout(_) | Q::Interpolation(_) | Q::Invariant | Q::Precise => false,
            };
            if !fine {
                let t = self.quote(spec);
                self.refuse(spec, format!("the qualifier `{t}` is not accepted on {what} in a .brdf shader"));
            }
        }
    }

    fn call(&mut self, e: &ast::Expr, name: &ast::Identifier) {
        let n = name.0.as_str();
        if self.decls.declares(n) {
            return;
        }
        let refused = ["barrier", "EmitVertex", "EndPrimitive", "EmitStreamVertex", "EndStreamPrimitive"].contains(&n)
            || ["memoryBarrier", "groupMemoryBarrier", "atomic", "image", "texture", "subgroup", "interpolateAt"]
                .iter()
                .any(|p| n.starts_with(p));
        if refused {
            let msg = format!("`{n}` is not accepted in a .brdf shader (no barriers, atomics, images, textures or subgroup operations)");
            self.refuse(e, msg);
        }
    }
}

impl Visitor for Checker<'_> {
    fn visit_identifier(&mut self, i: &ast::Identifier) -> Visit {
        if i.0.starts_with("gl_") {
            self.refuse(i, format!("`{}`: names starting with gl_ are reserved to GLSL", i.0));
        }
        Visit::Children
    }

    fn visit_type_name(&mut self, t: &ast::TypeName) -> Visit {
        if t.0.starts_with("gl_") {
            self.refuse(t, format!("`{}`: names starting with gl_ are reserved to GLSL", t.0));
        }
        Visit::Children
    }

    fn visit_layout_qualifier(&mut self, l: &ast::LayoutQualifier) -> Visit {
        self.refuse(l, "layout qualifiers are not accepted in a .brdf shader".into());
        Visit::Parent
    }

    fn visit_type_specifier_non_array(&mut self, t: &ast::TypeSpecifierNonArray) -> Visit {
        let opaque = Ty::of_non_array(t) == Ty::Unknown && !matches!(**t, ast::TypeSpecifierNonArrayData::Struct(_));
        if opaque {
            let what = self.quote(t);
            self.refuse(t, format!("type `{what}` is not accepted in a .brdf shader (no samplers, images or atomic counters)"));
        }
        Visit::Children
    }

    fn visit_expr(&mut self, e: &ast::Expr) -> Visit {
        if let ast::ExprData::FunCall(f, _) = &**e {
            if let Some(name) = f.as_ident() {
                self.call(e, name);
            }
        }
        if self.err.is_some() {
            Visit::Parent
        } else {
            Visit::Children
        }
    }

    fn visit_jump_statement(&mut self, j: &ast::JumpStatement) -> Visit {
        if **j == ast::JumpStatementData::Discard {
            self.refuse(j, "`discard` is not accepted in a .brdf shader".into());
        }
        Visit::Children
    }

    fn visit_function_parameter_declaration(&mut self, p: &ast::FunctionParameterDeclaration) -> Visit {
        let q = match &**p {
            ast::FunctionParameterDeclarationData::Named(q, _) | ast::FunctionParameterDeclarationData::Unnamed(q, _) => q,
        };
        self.qualifiers(q, "a function parameter", |s| matches!(s, S::Const | S::In | S::Out | S::InOut));
        Visit::Children
    }

    fn visit_function_prototype(&mut self, p: &ast::FunctionPrototype) -> Visit {
        self.qualifiers(&p.ty.qualifier, "a return type", |_| false);
        Visit::Children
    }

    fn visit_statement(&mut self, s: &ast::Statement) -> Visit {
        if let ast::StatementData::Declaration(d) = &**s {
            self.local(d);
        }
        Visit::Children
    }

    fn visit_condition(&mut self, c: &ast::Condition) -> Visit {
        if let ast::ConditionData::Assignment(t, _, _) = &**c {
            self.qualifiers(&t.qualifier, "a local variable", |s| *s == S::Const);
        }
        Visit::Children
    }

    fn visit_for_init_statement(&mut self, f: &ast::ForInitStatement) -> Visit {
        if let ast::ForInitStatementData::Declaration(d) = &**f {
            self.local(d);
        }
        Visit::Children
    }

    fn visit_struct_field_specifier(&mut self, f: &ast::StructFieldSpecifier) -> Visit {
        self.qualifiers(&f.qualifier, "a struct field", |_| false);
        Visit::Children
    }
}

impl Checker<'_> {
    /// A declaration in a function: variables with no storage qualifier but `const`.
    fn local(&mut self, d: &ast::Declaration) {
        match &**d {
            D::InitDeclaratorList(l) => self.qualifiers(&l.head.ty.qualifier, "a local variable", |s| *s == S::Const),
            D::Precision(..) => {}
            _ => {
                let what = self.quote(d);
                self.refuse(d, format!("`{what}` is not accepted inside a function in a .brdf shader"));
            }
        }
    }
}
