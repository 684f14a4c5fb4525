//! At f16, the int -> float conversions that GLSL makes implicitly at f32 but that do not exist
//! for float16_t, made explicit: wherever an int-typed expression meets a float operand
//! (arithmetic, comparison, assignment, compound assignment, initializer, return from a float
//! function, argument of a float parameter of a user function, mixed arguments of a built-in,
//! ternary branches, struct and array constructors), a decimal integer literal becomes a
//! float16 literal (`2` -> `2.0hf`) and any other int expression is wrapped in `float16_t(...)`
//! (`f16vecN(...)` for an ivecN). No conversion where GLSL would not convert: `1/2` stays 0.
//!
//! The types come from a small inference over the subset: literals, the variables and
//! parameters in scope, the user functions' return types, constructors, swizzles, indexing and
//! the built-ins' result types ([`super::types`]). An expression of unknown type is left alone.
//!
//! The same scoped walk, at every precision, confines writes: an assignment, `++`/`--`, or an
//! argument to an `out`/`inout` parameter (user functions, `modf`, `frexp`) must have a local
//! variable or parameter of the function as its root, never one of the file's parameters
//! (BRDF Explorer's uniforms; globals in shadelab), a file-scope constant, or a name the file
//! does not declare (another snippet's globals).

use super::decls::{self, Decls, Sig};
use super::edits::Edit;
use super::types::{self, Base, Ty};
use super::{span, text, ParamType, Precision, SourceError};
use glsl_lang::ast::{self, BinaryOpData as B, ExprData as E, StatementData as St};
use std::collections::HashMap;

pub fn edits(
    tu: &ast::TranslationUnit,
    src: &str,
    decls: &Decls,
    params: &[(&str, ParamType)],
    p: Precision,
    out: &mut Vec<Edit>,
) -> Result<(), SourceError> {
    let globals = params
        .iter()
        .map(|(n, t)| {
            let ty = match t {
                ParamType::Float => Ty::FLOAT,
                ParamType::Bool => Ty::BOOL,
                ParamType::Color => Ty::Vec(Base::Float, 3),
            };
            (n.to_string(), ty)
        })
        .collect();
    let params = params.iter().map(|(n, _)| *n).collect();
    let mut c = Conv { src, decls, scopes: vec![globals], ret: Ty::Void, f16: p == Precision::F16, params, err: None, out };
    for ed in &tu.0 {
        match &**ed {
            ast::ExternalDeclarationData::FunctionDefinition(f) => c.function(f),
            ast::ExternalDeclarationData::Declaration(d) => c.declaration(d),
            ast::ExternalDeclarationData::Preprocessor(_) => {}
        }
    }
    c.err.map_or(Ok(()), Err)
}

struct Conv<'a, 'o> {
    src: &'a str,
    decls: &'a Decls,
    scopes: Vec<HashMap<String, Ty>>,
    /// The return type of the function being walked.
    ret: Ty,
    /// Conversions are made (else only writes are checked).
    f16: bool,
    params: Vec<&'a str>,
    err: Option<SourceError>,
    out: &'o mut Vec<Edit>,
}

impl Conv<'_, '_> {
    fn declare(&mut self, name: &ast::Identifier, t: Ty) {
        if let Some(s) = self.scopes.last_mut() {
            s.insert(name.0.to_string(), t);
        }
    }

    fn lookup(&self, name: &str) -> Ty {
        self.scopes.iter().rev().find_map(|s| s.get(name).cloned()).unwrap_or(Ty::Unknown)
    }

    fn scoped(&mut self, f: impl FnOnce(&mut Self)) {
        self.scopes.push(HashMap::new());
        f(self);
        self.scopes.pop();
    }

    fn function(&mut self, f: &ast::FunctionDefinition) {
        self.ret = Ty::of(&f.prototype.ty.ty);
        self.scoped(|c| {
            for p in &f.prototype.parameters {
                if let ast::FunctionParameterDeclarationData::Named(_, d) = &**p {
                    c.declare(&d.ident.ident, decls::param_ty(d));
                }
            }
            for s in &f.statement.statement_list {
                c.statement(s);
            }
        });
        self.ret = Ty::Void;
    }

    fn declaration(&mut self, d: &ast::Declaration) {
        let ast::DeclarationData::InitDeclaratorList(l) = &**d else { return };
        let base = Ty::of(&l.head.ty.ty);
        if let Some(name) = &l.head.name {
            let t = base.clone().arrayed(decls::dims(&l.head.array_specifier));
            if let Some(i) = &l.head.initializer {
                self.initializer(i, &t);
            }
            self.declare(name, t);
        }
        for decl in &l.tail {
            let t = base.clone().arrayed(decls::dims(&decl.ident.array_spec));
            if let Some(i) = &decl.initializer {
                self.initializer(i, &t);
            }
            self.declare(&decl.ident.ident, t);
        }
    }

    fn initializer(&mut self, i: &ast::Initializer, t: &Ty) {
        match &**i {
            ast::InitializerData::Simple(e) => {
                let et = self.expr(e);
                self.coerce(e, &et, t);
            }
            ast::InitializerData::List(items) => {
                for (k, item) in items.iter().enumerate() {
                    let element = self.element(t, k);
                    self.initializer(item, &element);
                }
            }
        }
    }

    /// The type of the `k`-th element of an initializer list or constructor of type `t`.
    fn element(&self, t: &Ty, k: usize) -> Ty {
        match t {
            Ty::Struct(name) => self.decls.structs.get(name).and_then(|f| f.get(k)).map_or(Ty::Unknown, |f| f.1.clone()),
            Ty::Vec(b, _) => Ty::Scalar(*b),
            other => other.index(),
        }
    }

    fn statement(&mut self, s: &ast::Statement) {
        match &**s {
            St::Declaration(d) => self.declaration(d),
            St::Expression(e) => {
                if let Some(e) = &e.0 {
                    self.expr(e);
                }
            }
            St::Selection(sel) => {
                self.expr(&sel.cond);
                match &*sel.rest {
                    ast::SelectionRestStatementData::Statement(a) => self.scoped(|c| c.statement(a)),
                    ast::SelectionRestStatementData::Else(a, b) => {
                        self.scoped(|c| c.statement(a));
                        self.scoped(|c| c.statement(b));
                    }
                }
            }
            St::Switch(sw) => {
                self.expr(&sw.head);
                self.scoped(|c| sw.body.iter().for_each(|s| c.statement(s)));
            }
            St::CaseLabel(l) => {
                if let ast::CaseLabelData::Case(e) = &**l {
                    self.expr(e);
                }
            }
            St::Iteration(it) => self.scoped(|c| c.iteration(it)),
            St::Jump(j) => {
                if let ast::JumpStatementData::Return(Some(e)) = &**j {
                    let (t, ret) = (self.expr(e), self.ret.clone());
                    self.coerce(e, &t, &ret);
                }
            }
            St::Compound(c) => self.scoped(|c2| c.statement_list.iter().for_each(|s| c2.statement(s))),
        }
    }

    fn iteration(&mut self, it: &ast::IterationStatement) {
        match &**it {
            ast::IterationStatementData::While(cond, body) => {
                self.condition(cond);
                self.statement(body);
            }
            ast::IterationStatementData::DoWhile(body, e) => {
                self.scoped(|c| c.statement(body));
                self.expr(e);
            }
            ast::IterationStatementData::For(init, rest, body) => {
                match &**init {
                    ast::ForInitStatementData::Expression(e) => {
                        if let Some(e) = e {
                            self.expr(e);
                        }
                    }
                    ast::ForInitStatementData::Declaration(d) => self.declaration(d),
                }
                if let Some(cond) = &rest.condition {
                    self.condition(cond);
                }
                if let Some(e) = &rest.post_expr {
                    self.expr(e);
                }
                self.scoped(|c| c.statement(body));
            }
        }
    }

    fn condition(&mut self, cond: &ast::Condition) {
        match &**cond {
            ast::ConditionData::Expr(e) => {
                self.expr(e);
            }
            ast::ConditionData::Assignment(t, name, init) => {
                let t = Ty::of(&t.ty);
                self.initializer(init, &t);
                self.declare(name, t);
            }
        }
    }
}

impl Conv<'_, '_> {
    /// The type of `e`, its conversions made on the way.
    fn expr(&mut self, e: &ast::Expr) -> Ty {
        match &**e {
            E::Variable(id) => self.lookup(id.0.as_str()),
            E::IntConst(_) => Ty::INT,
            E::UIntConst(_) => Ty::Scalar(Base::UInt),
            E::BoolConst(_) => Ty::BOOL,
            E::FloatConst(_) => Ty::FLOAT,
            E::DoubleConst(_) => Ty::Scalar(Base::Double),
            E::Unary(op, x) => {
                let t = self.expr(x);
                if matches!(**op, ast::UnaryOpData::Inc | ast::UnaryOpData::Dec) {
                    self.written(x);
                }
                if **op == ast::UnaryOpData::Not {
                    Ty::BOOL
                } else {
                    t
                }
            }
            E::Binary(op, l, r) => self.binary(op, l, r),
            E::Ternary(c, a, b) => {
                self.expr(c);
                let (ta, tb) = (self.expr(a), self.expr(b));
                self.meet(a, &ta, b, &tb);
                if tb.is_float() && !ta.is_float() {
                    tb
                } else {
                    ta
                }
            }
            E::Assignment(l, _, r) => {
                let (tl, tr) = (self.expr(l), self.expr(r));
                self.written(l);
                self.coerce(r, &tr, &tl);
                tl
            }
            E::Bracket(x, i) => {
                let t = self.expr(x);
                self.expr(i);
                t.index()
            }
            E::FunCall(f, args) => self.call(f, args),
            E::Dot(x, field) => {
                let t = self.expr(x);
                self.field(&t, field.0.as_str())
            }
            E::PostInc(x) | E::PostDec(x) => {
                self.written(x);
                self.expr(x)
            }
            E::Comma(a, b) => {
                self.expr(a);
                self.expr(b)
            }
        }
    }

    fn binary(&mut self, op: &ast::BinaryOp, l: &ast::Expr, r: &ast::Expr) -> Ty {
        let (tl, tr) = (self.expr(l), self.expr(r));
        match **op {
            B::Or | B::Xor | B::And => Ty::BOOL,
            B::Equal | B::NonEqual | B::Lt | B::Gt | B::Lte | B::Gte => {
                self.meet(l, &tl, r, &tr);
                Ty::BOOL
            }
            B::Add | B::Sub | B::Mult | B::Div => {
                self.meet(l, &tl, r, &tr);
                types::arith(&tl, &tr, **op == B::Mult)
            }
            B::Mod | B::BitOr | B::BitXor | B::BitAnd | B::LShift | B::RShift => tl,
        }
    }

    fn field(&self, t: &Ty, name: &str) -> Ty {
        match t {
            Ty::Struct(s) => {
                self.decls.structs.get(s).and_then(|fields| fields.iter().find(|f| f.0 == name)).map_or(Ty::Unknown, |f| f.1.clone())
            }
            Ty::Scalar(b) | Ty::Vec(b, _) => match name.len() {
                1 => Ty::Scalar(*b),
                n @ 2..=4 => Ty::Vec(*b, n as u8),
                _ => Ty::Unknown,
            },
            _ => Ty::Unknown,
        }
    }

    fn call(&mut self, f: &ast::FunIdentifier, args: &[ast::Expr]) -> Ty {
        let tys: Vec<Ty> = args.iter().map(|a| self.expr(a)).collect();
        match &**f {
            ast::FunIdentifierData::TypeSpecifier(ts) => {
                let t = Ty::of(ts);
                if matches!(t, Ty::Array(_) | Ty::Struct(_)) {
                    for (k, (a, at)) in args.iter().zip(&tys).enumerate() {
                        let element = self.element(&t, k);
                        self.coerce(a, at, &element);
                    }
                }
                t
            }
            ast::FunIdentifierData::Expr(fe) => match &***fe {
                E::Variable(id) => self.named_call(id.0.as_str(), args, &tys),
                E::Dot(x, m) if m.0 == "length" => {
                    self.expr(x);
                    Ty::INT
                }
                _ => {
                    self.expr(fe);
                    Ty::Unknown
                }
            },
        }
    }

    fn named_call(&mut self, name: &str, args: &[ast::Expr], tys: &[Ty]) -> Ty {
        if let Some(sigs) = self.decls.funcs.get(name) {
            let Some(sig) = pick(sigs, tys) else { return Ty::Unknown };
            for (((a, at), pt), w) in args.iter().zip(tys).zip(&sig.params).zip(&sig.writes) {
                self.coerce(a, at, pt);
                if *w {
                    self.written(a);
                }
            }
            return sig.ret.clone();
        }
        if self.decls.structs.contains_key(name) {
            let t = Ty::Struct(name.to_string());
            for (k, (a, at)) in args.iter().zip(tys).enumerate() {
                let element = self.element(&t, k);
                self.coerce(a, at, &element);
            }
            return t;
        }
        if let ("modf" | "frexp", Some(a)) = (name, args.get(1)) {
            self.written(a);
        }
        if !types::keeps_int_args(name) && tys.iter().any(Ty::is_float) {
            for (a, at) in args.iter().zip(tys) {
                if at.is_int() {
                    self.convert(a, at);
                }
            }
        }
        types::builtin(name, tys)
    }
}

/// The overload of a user function that a call with arguments `tys` means.
fn pick<'s>(sigs: &'s [Sig], tys: &[Ty]) -> Option<&'s Sig> {
    let same_arity: Vec<&Sig> = sigs.iter().filter(|s| s.params.len() == tys.len()).collect();
    let accepts = |p: &Ty, t: &Ty| p == t || *t == Ty::Unknown || (p.is_float() && t.is_int() && t.with_base(Base::Float) == *p);
    same_arity.iter().find(|s| s.params.iter().zip(tys).all(|(p, t)| accepts(p, t))).or(same_arity.first()).copied()
}

impl Conv<'_, '_> {
    /// Where `a` and `b` meet as operands: the int one converted if the other is float.
    fn meet(&mut self, a: &ast::Expr, ta: &Ty, b: &ast::Expr, tb: &Ty) {
        if ta.is_float() && tb.is_int() {
            self.convert(b, tb);
        } else if tb.is_float() && ta.is_int() {
            self.convert(a, ta);
        }
    }

    /// `e` of type `t` converted if it goes where a `target` is expected.
    fn coerce(&mut self, e: &ast::Expr, t: &Ty, target: &Ty) {
        if target.is_float() && t.is_int() {
            self.convert(e, t);
        }
    }

    /// `e`, an int expression of type `t`, made a float16 one: `2` -> `2.0hf`, `-2` ->
    /// `-2.0hf`, anything else `float16_t(e)` (`f16vecN(e)` for an ivecN).
    fn convert(&mut self, e: &ast::Expr, t: &Ty) {
        if !self.f16 {
            return;
        }
        match &**e {
            E::IntConst(_) if self.decimal(e) => {
                if let (Some((a, b)), Some(lit)) = (span(e), text(self.src, e)) {
                    self.out.push(Edit::replace(a, b, format!("{lit}.0hf")));
                }
            }
            E::Unary(op, x) if matches!(**op, ast::UnaryOpData::Minus | ast::UnaryOpData::Add) && self.decimal(x) => self.convert(x, t),
            _ => {
                if let Some((a, b)) = span(e) {
                    let open = format!("{}(", t.f16_name());
                    self.out.extend(Edit::wrap(a, b, &open, ")"));
                }
            }
        }
    }

    /// `e` is written: its root must be a local variable or a parameter of the function.
    fn written(&mut self, e: &ast::Expr) {
        let mut root = e;
        while let E::Dot(x, _) | E::Bracket(x, _) = &**root {
            root = x;
        }
        let E::Variable(id) = &**root else { return };
        let name = id.0.as_str();
        let what = match self.scopes.iter().rposition(|s| s.contains_key(name)) {
            Some(depth) if depth > 0 => return,
            Some(_) if self.params.contains(&name) => "is a parameter of the .brdf file: a .brdf shader may not assign to it",
            Some(_) => "is a file-scope constant: a .brdf shader may not assign to it",
            None => "is not declared in this .brdf shader: it may only assign to its own local variables",
        };
        if self.err.is_none() {
            self.err = Some(SourceError::at(self.src, span(e).map_or(0, |s| s.0), format!("`{name}` {what}")));
        }
    }

    /// `e` is an int literal written in decimal (not octal `010` nor hex `0x10`).
    fn decimal(&self, e: &ast::Expr) -> bool {
        let is_int = matches!(**e, E::IntConst(_));
        let lit = text(self.src, e).unwrap_or("");
        is_int && !lit.is_empty() && lit.bytes().all(|c| c.is_ascii_digit()) && (lit == "0" || !lit.starts_with('0'))
    }
}
