//! What the shader declares at file scope: the names that get the prefix, the signatures of
//! its functions and the fields of its structs (for the f16 type inference).

use super::types::Ty;
use super::SourceError;
use glsl_lang::ast::{self, DeclarationData as D, ExternalDeclarationData as X};
use std::collections::HashMap;

/// A user function's signature.
#[derive(Clone, Debug, PartialEq)]
pub struct Sig {
    pub ret: Ty,
    pub params: Vec<Ty>,
    /// Which parameters are `out` or `inout` (the call writes its argument).
    pub writes: Vec<bool>,
}

#[derive(Clone, Debug, Default)]
pub struct Decls {
    /// Functions, consts and structs, in the order first declared, each once.
    pub names: Vec<String>,
    /// The signatures of each function name (overloads included).
    pub funcs: HashMap<String, Vec<Sig>>,
    /// The fields of each struct, in order.
    pub structs: HashMap<String, Vec<(String, Ty)>>,
}

impl Decls {
    fn add_name(&mut self, n: &str) {
        if !self.names.iter().any(|m| m == n) {
            self.names.push(n.to_string());
        }
    }

    pub fn declares(&self, n: &str) -> bool {
        self.names.iter().any(|m| m == n)
    }
}

pub fn collect(tu: &ast::TranslationUnit, _src: &str) -> Result<Decls, SourceError> {
    let mut d = Decls::default();
    for ed in &tu.0 {
        match &**ed {
            X::FunctionDefinition(f) => function(&mut d, &f.prototype),
            X::Declaration(decl) => match &**decl {
                D::FunctionPrototype(p) => function(&mut d, p),
                D::InitDeclaratorList(l) => declarators(&mut d, l),
                _ => {}
            },
            X::Preprocessor(_) => {}
        }
    }
    Ok(d)
}

fn function(d: &mut Decls, p: &ast::FunctionPrototype) {
    let name = p.name.0.as_str();
    d.add_name(name);
    let sig = Sig { ret: Ty::of(&p.ty.ty), params: params(p), writes: writes(p) };
    let sigs = d.funcs.entry(name.to_string()).or_default();
    if !sigs.contains(&sig) {
        sigs.push(sig);
    }
}

/// The parameter types of a prototype (`f(void)` has none).
pub fn params(p: &ast::FunctionPrototype) -> Vec<Ty> {
    p.parameters
        .iter()
        .map(|par| match &**par {
            ast::FunctionParameterDeclarationData::Named(_, decl) => param_ty(decl),
            ast::FunctionParameterDeclarationData::Unnamed(_, ts) => Ty::of(ts),
        })
        .filter(|t| *t != Ty::Void)
        .collect()
}

/// Which parameters of a prototype are `out` or `inout`.
fn writes(p: &ast::FunctionPrototype) -> Vec<bool> {
    use ast::{StorageQualifierData as S, TypeQualifierSpecData as Q};
    p.parameters
        .iter()
        .filter_map(|par| {
            let (q, ty) = match &**par {
                ast::FunctionParameterDeclarationData::Named(q, decl) => (q, param_ty(decl)),
                ast::FunctionParameterDeclarationData::Unnamed(q, ts) => (q, Ty::of(ts)),
            };
            let out = q.iter().flat_map(|q| &q.qualifiers).any(|s| matches!(&**s, Q::Storage(s) if matches!(**s, S::Out | S::InOut)));
            (ty != Ty::Void).then_some(out)
        })
        .collect()
}

pub fn param_ty(decl: &ast::FunctionParameterDeclarator) -> Ty {
    Ty::of(&decl.ty).arrayed(dims(&decl.ident.array_spec))
}

pub fn dims(a: &Option<ast::ArraySpecifier>) -> usize {
    a.as_ref().map_or(0, |a| a.dimensions.len())
}

fn declarators(d: &mut Decls, l: &ast::InitDeclaratorList) {
    let head = &l.head;
    if let ast::TypeSpecifierNonArrayData::Struct(s) = &*head.ty.ty.ty {
        structure(d, s);
    }
    if let Some(n) = &head.name {
        d.add_name(n.0.as_str());
    }
    for t in &l.tail {
        d.add_name(t.ident.ident.0.as_str());
    }
}

fn structure(d: &mut Decls, s: &ast::StructSpecifier) {
    let Some(name) = &s.name else { return };
    d.add_name(name.0.as_str());
    let mut fields = Vec::new();
    for f in &s.fields {
        for id in &f.identifiers {
            fields.push((id.ident.0.to_string(), Ty::of(&f.ty).arrayed(dims(&id.array_spec))));
        }
    }
    d.structs.insert(name.0.to_string(), fields);
}
