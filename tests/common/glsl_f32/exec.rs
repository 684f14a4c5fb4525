//! The statements: declarations, expression statements, if/else, for/while/do loops, return,
//! break and continue, blocks; and calls of the file's own functions (in, out and inout
//! parameters; a user function of a built-in's name and arity hides the built-in).
use super::value::{ty_of, Ty, Value, R};
use super::Interp;
use glsl_lang::ast::{self, DeclarationData as D, StatementData as S};

/// What a statement did to the control flow.
pub enum Flow {
    Next,
    Break,
    Continue,
    Return(Value),
}

/// Loops stop with an error past this many iterations (a file's loop that never ends).
const MAX_ITERATIONS: usize = 1 << 20;

impl<'a> Interp<'a> {
    pub(super) fn block(&mut self, list: &'a [ast::Statement]) -> R<Flow> {
        let mark = self.vars.len();
        let mut flow = Flow::Next;
        for s in list {
            flow = self.statement(s)?;
            if !matches!(flow, Flow::Next) {
                break;
            }
        }
        self.vars.truncate(mark);
        Ok(flow)
    }

    fn statement(&mut self, s: &'a ast::Statement) -> R<Flow> {
        match &s.content {
            S::Declaration(d) => self.declaration(d).map(|_| Flow::Next),
            S::Expression(e) => {
                if let Some(e) = &e.0 {
                    self.expr(e)?;
                }
                Ok(Flow::Next)
            }
            S::Compound(c) => self.block(&c.statement_list),
            S::Selection(sel) => {
                let c = self.expr(&sel.cond)?.as_bool()?;
                match &sel.rest.content {
                    ast::SelectionRestStatementData::Statement(t) if c => self.scoped(t),
                    ast::SelectionRestStatementData::Statement(_) => Ok(Flow::Next),
                    ast::SelectionRestStatementData::Else(t, f) => self.scoped(if c { t } else { f }),
                }
            }
            S::Iteration(it) => self.iteration(it),
            S::Jump(j) => match &j.content {
                ast::JumpStatementData::Break => Ok(Flow::Break),
                ast::JumpStatementData::Continue => Ok(Flow::Continue),
                ast::JumpStatementData::Return(e) => Ok(Flow::Return(match e {
                    Some(e) => self.expr(e)?,
                    None => Value::Void,
                })),
                ast::JumpStatementData::Discard => Err("discard".into()),
            },
            S::Switch(_) | S::CaseLabel(_) => Err("switch".into()),
        }
    }

    /// One statement in a scope of its own (an if's branch, a loop's body).
    fn scoped(&mut self, s: &'a ast::Statement) -> R<Flow> {
        let mark = self.vars.len();
        let r = self.statement(s);
        self.vars.truncate(mark);
        r
    }

    pub(super) fn declaration(&mut self, d: &'a ast::Declaration) -> R<()> {
        let list = match &d.content {
            D::InitDeclaratorList(l) => l,
            D::Precision(..) => return Ok(()),
            D::FunctionPrototype(_) => return Ok(()),
            other => return Err(format!("declaration {other:?}")),
        };
        let ty = ty_of(&list.head.ty.ty)?;
        if list.head.array_specifier.is_some() {
            return Err("arrays".into());
        }
        if let Some(name) = &list.head.name {
            self.define(name.as_str(), ty, list.head.initializer.as_ref())?;
        }
        for t in &list.tail {
            if t.ident.array_spec.is_some() {
                return Err("arrays".into());
            }
            self.define(t.ident.ident.as_str(), ty, t.initializer.as_ref())?;
        }
        Ok(())
    }

    /// A new variable, in scope after its initializer (GLSL's rule).
    fn define(&mut self, name: &'a str, ty: Ty, init: Option<&'a ast::Initializer>) -> R<()> {
        let v = match init.map(|i| &i.content) {
            Some(ast::InitializerData::Simple(e)) => self.expr(e)?.implicit(ty)?,
            Some(ast::InitializerData::List(_)) => return Err("initializer lists".into()),
            None => Value::zero(ty),
        };
        self.vars.push((name, ty, v));
        Ok(())
    }

    fn condition(&mut self, c: &'a ast::Condition) -> R<bool> {
        match &c.content {
            ast::ConditionData::Expr(e) => self.expr(e)?.as_bool(),
            ast::ConditionData::Assignment(..) => Err("a declaration as a loop condition".into()),
        }
    }

    fn iteration(&mut self, it: &'a ast::IterationStatement) -> R<Flow> {
        let mark = self.vars.len();
        let r = self.looping(it);
        self.vars.truncate(mark);
        r
    }

    fn looping(&mut self, it: &'a ast::IterationStatement) -> R<Flow> {
        use ast::IterationStatementData as I;
        if let I::For(init, _, _) = &it.content {
            match &init.content {
                ast::ForInitStatementData::Expression(Some(e)) => {
                    self.expr(e)?;
                }
                ast::ForInitStatementData::Expression(None) => {}
                ast::ForInitStatementData::Declaration(d) => self.declaration(d)?,
            }
        }
        for n in 0.. {
            if n == MAX_ITERATIONS {
                return Err(format!("a loop past {MAX_ITERATIONS} iterations"));
            }
            let go = match &it.content {
                I::While(c, _) => self.condition(c)?,
                I::For(_, rest, _) => rest.condition.as_ref().map_or(Ok(true), |c| self.condition(c))?,
                I::DoWhile(..) => true,
            };
            if !go {
                break;
            }
            let body = match &it.content {
                I::While(_, b) | I::For(_, _, b) | I::DoWhile(b, _) => b,
            };
            match self.scoped(body)? {
                Flow::Break => break,
                Flow::Return(v) => return Ok(Flow::Return(v)),
                Flow::Next | Flow::Continue => {}
            }
            match &it.content {
                I::For(_, rest, _) => {
                    if let Some(e) = &rest.post_expr {
                        self.expr(e)?;
                    }
                }
                I::DoWhile(_, c) if !self.expr(c)?.as_bool()? => break,
                _ => {}
            }
        }
        Ok(Flow::Next)
    }

    /// A call of the file's function `f`: arguments converted to the parameters' types, the
    /// body in a frame of its own, out and inout parameters copied back to the arguments.
    pub(super) fn call_user(&mut self, f: &'a ast::FunctionDefinition, args: &'a [ast::Expr], values: Vec<Value>) -> R<Value> {
        let proto = &f.prototype;
        let mut frame = Vec::new();
        let mut outs = Vec::new();
        for (i, (p, v)) in proto.parameters.iter().zip(values).enumerate() {
            let (q, ty, name) = match &p.content {
                ast::FunctionParameterDeclarationData::Named(q, d) => (q, ty_of(&d.ty)?, Some(d.ident.ident.as_str())),
                ast::FunctionParameterDeclarationData::Unnamed(q, t) => (q, ty_of(t)?, None),
            };
            let (is_in, is_out) = direction(q.as_ref());
            let v = if is_in { v.implicit(ty)? } else { Value::zero(ty) };
            if let Some(name) = name {
                frame.push((name, ty, v));
                if is_out {
                    outs.push((frame.len() - 1, &args[i]));
                }
            }
        }
        self.depth += 1;
        if self.depth > 64 {
            return Err("recursion".into());
        }
        let saved = std::mem::replace(&mut self.vars, frame);
        let flow = self.block(&f.statement.statement_list);
        let frame = std::mem::replace(&mut self.vars, saved);
        self.depth -= 1;
        let ret = ty_of(&proto.ty.ty)?;
        let v = match flow? {
            Flow::Return(v) => v.implicit(ret)?,
            _ if ret == Ty::Void => Value::Void,
            _ => return Err(format!("{} ends without a return", proto.name.as_str())),
        };
        for (i, arg) in outs {
            self.store(arg, frame[i].2)?;
        }
        Ok(v)
    }
}

/// (in, out) of a parameter's qualifiers: `in` (the default), `out`, `inout`.
fn direction(q: Option<&ast::TypeQualifier>) -> (bool, bool) {
    use ast::{StorageQualifierData as Q, TypeQualifierSpecData as T};
    let mut d = (true, false);
    for s in q.iter().flat_map(|q| &q.qualifiers) {
        if let T::Storage(s) = &s.content {
            match &s.content {
                Q::Out => d = (false, true),
                Q::InOut => d = (true, true),
                _ => {}
            }
        }
    }
    d
}
