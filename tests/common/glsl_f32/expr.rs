//! The expressions: literals, variables, unary and binary operators (&&, || and ?: short
//! circuit), assignments (=, +=, -=, *=, /=, to a variable, a swizzle or an index), ++/--,
//! swizzles, indexing, constructors and calls.
use super::value::{binary, construct, swizzle, ty_named, ty_of, Ty, Value, R};
use super::{builtins, Interp};
use glsl_lang::ast::{self, BinaryOpData as B, ExprData as E, UnaryOpData as U};

impl<'a> Interp<'a> {
    pub(super) fn expr(&mut self, e: &'a ast::Expr) -> R<Value> {
        match &e.content {
            E::Variable(id) => self.load(id.as_str()),
            E::IntConst(i) => Ok(Value::Int(*i)),
            E::UIntConst(_) => Err("uint".into()),
            E::BoolConst(b) => Ok(Value::Bool(*b)),
            E::FloatConst(f) => Ok(Value::Float(*f)),
            E::DoubleConst(_) => Err("double literals".into()),
            E::Unary(op, x) => self.unary(op, x),
            E::Binary(op, a, b) => self.binary_expr(op, a, b),
            E::Ternary(c, t, f) => {
                let c = self.expr(c)?.as_bool()?;
                self.expr(if c { t } else { f })
            }
            E::Assignment(lhs, op, rhs) => {
                let r = self.expr(rhs)?;
                let v = match assign_op(op)? {
                    None => r,
                    Some(b) => binary(&b, &self.expr(lhs)?, &r)?,
                };
                self.store(lhs, v)?;
                self.expr(lhs)
            }
            E::Bracket(x, i) => {
                let (v, i) = (self.expr(x)?, self.expr(i)?.as_int()?);
                match v {
                    Value::Vec(n, c) if (0..n as i32).contains(&i) => Ok(Value::Float(c[i as usize])),
                    v => Err(format!("index {i} of a {:?}", v.ty())),
                }
            }
            E::Dot(x, field) => {
                let v = self.expr(x)?;
                let Value::Vec(n, c) = v else { return Err(format!(".{} of a {:?}", field.as_str(), v.ty())) };
                let idx = swizzle(field.as_str(), n)?;
                Ok(if idx.len() == 1 { Value::Float(c[idx[0]]) } else { Value::vec(&idx.iter().map(|&i| c[i]).collect::<Vec<_>>()) })
            }
            E::FunCall(f, args) => self.call(f, args),
            E::PostInc(x) | E::PostDec(x) => {
                let old = self.expr(x)?;
                let step = if matches!(e.content, E::PostInc(_)) { B::Add } else { B::Sub };
                let new = binary(&step, &old, &Value::Int(1))?.implicit(old.ty())?;
                self.store(x, new)?;
                Ok(old)
            }
            E::Comma(a, b) => {
                self.expr(a)?;
                self.expr(b)
            }
        }
    }

    fn unary(&mut self, op: &ast::UnaryOp, x: &'a ast::Expr) -> R<Value> {
        let v = self.expr(x)?;
        match &op.content {
            U::Add => Ok(v),
            U::Minus => match v {
                Value::Int(i) => Ok(Value::Int(i.wrapping_neg())),
                v => v.map(|c| -c),
            },
            U::Not => Ok(Value::Bool(!v.as_bool()?)),
            U::Complement => Ok(Value::Int(!v.as_int()?)),
            U::Inc | U::Dec => {
                let step = if matches!(op.content, U::Inc) { B::Add } else { B::Sub };
                let new = binary(&step, &v, &Value::Int(1))?.implicit(v.ty())?;
                self.store(x, new)?;
                Ok(new)
            }
        }
    }

    fn binary_expr(&mut self, op: &ast::BinaryOp, a: &'a ast::Expr, b: &'a ast::Expr) -> R<Value> {
        let x = self.expr(a)?;
        match &op.content {
            B::And if !x.as_bool()? => Ok(Value::Bool(false)),
            B::Or if x.as_bool()? => Ok(Value::Bool(true)),
            op => binary(op, &x, &self.expr(b)?),
        }
    }

    fn load(&self, name: &str) -> R<Value> {
        if let Some((_, _, v)) = self.vars.iter().rev().find(|(n, _, _)| *n == name) {
            return Ok(*v);
        }
        self.globals.get(name).copied().ok_or_else(|| format!("unknown variable {name}"))
    }

    /// Writes `v` to the place `lhs` names: a local, a swizzle or an index of one.
    pub(super) fn store(&mut self, lhs: &'a ast::Expr, v: Value) -> R<()> {
        let (name, comps) = match &lhs.content {
            E::Variable(id) => (id.as_str(), None),
            E::Dot(x, f) => match &x.content {
                E::Variable(id) => (id.as_str(), Some(Err(f.as_str()))),
                _ => return Err("assignment to a nested field".into()),
            },
            E::Bracket(x, i) => match &x.content {
                E::Variable(id) => (id.as_str(), Some(Ok(self.expr(i)?.as_int()?))),
                _ => return Err("assignment to a nested index".into()),
            },
            _ => return Err("assignment to an expression".into()),
        };
        let Some(slot) = self.vars.iter_mut().rev().find(|(n, _, _)| *n == name) else {
            return Err(format!("assignment to {name}, not a local"));
        };
        let ty = slot.1;
        match (comps, &mut slot.2) {
            (None, old) => *old = v.implicit(ty)?,
            (Some(sel), Value::Vec(n, c)) => {
                let idx = match sel {
                    Ok(i) if (0..*n as i32).contains(&i) => vec![i as usize],
                    Ok(i) => return Err(format!("index {i} of a vec{n}")),
                    Err(s) => swizzle(s, *n)?,
                };
                let new = v.floats()?;
                if new.len() != idx.len() {
                    return Err(format!("{} components to {}", new.len(), idx.len()));
                }
                for (k, &i) in idx.iter().enumerate() {
                    c[i] = new[k];
                }
            }
            (Some(_), old) => return Err(format!("a component of a {:?}", old.ty())),
        }
        Ok(())
    }

    fn call(&mut self, f: &'a ast::FunIdentifier, args: &'a [ast::Expr]) -> R<Value> {
        let mut values = Vec::with_capacity(args.len());
        for a in args {
            values.push(self.expr(a)?);
        }
        let name = match &f.content {
            ast::FunIdentifierData::TypeSpecifier(t) => return construct(ty_of(t)?, &values),
            ast::FunIdentifierData::Expr(_) => f.as_ident().ok_or("a call of an expression")?.as_str(),
        };
        if let Some(def) = self.user_function(name, &values)? {
            return self.call_user(def, args, values);
        }
        if let Some(ty) = ty_named(name) {
            return construct(ty, &values);
        }
        builtins::call(name, &values).unwrap_or_else(|| Err(format!("function {name} of {} arguments", values.len())))
    }

    /// The file's function `name` these arguments select: same arity, each argument of the
    /// parameter's type or convertible to it; None if the file has no function of that name.
    fn user_function(&self, name: &str, values: &[Value]) -> R<Option<&'a ast::FunctionDefinition>> {
        let Some(defs) = self.functions.get(name) else { return Ok(None) };
        let fits = |d: &&'a ast::FunctionDefinition, exact: bool| {
            let ps = &d.prototype.parameters;
            ps.len() == values.len()
                && ps.iter().zip(values).all(|(p, v)| {
                    let t = match &p.content {
                        ast::FunctionParameterDeclarationData::Named(_, d) => ty_of(&d.ty),
                        ast::FunctionParameterDeclarationData::Unnamed(_, t) => ty_of(t),
                    };
                    t.is_ok_and(|t| t == v.ty() || (!exact && t == Ty::Float && v.ty() == Ty::Int))
                })
        };
        let found = defs.iter().find(|d| fits(d, true)).or_else(|| defs.iter().find(|d| fits(d, false)));
        Ok(found.copied())
    }
}

/// The arithmetic of a compound assignment (None for `=`).
fn assign_op(op: &ast::AssignmentOp) -> R<Option<B>> {
    use ast::AssignmentOpData as A;
    Ok(match &op.content {
        A::Equal => None,
        A::Add => Some(B::Add),
        A::Sub => Some(B::Sub),
        A::Mult => Some(B::Mult),
        A::Div => Some(B::Div),
        A::Mod => Some(B::Mod),
        other => return Err(format!("assignment {other:?}")),
    })
}
