//! Every top-level name the shader declares (functions, consts, structs) and every parameter
//! becomes `{prefix}_{name}` at every occurrence: declarations, uses, calls, struct types and
//! constructors, and the locals that shadow them (renamed consistently). Never a field
//! selection after `.` (swizzles, struct fields) nor a struct's field declarations.

use super::edits::Edit;
use super::span;
use glsl_lang::ast;
use glsl_lang::visitor::{Host, Visit, Visitor};
use std::collections::HashSet;

pub fn edits(tu: &ast::TranslationUnit, names: &[String], prefix: &str, out: &mut Vec<Edit>) {
    let mut r = Renamer { names: names.iter().map(String::as_str).collect(), prefix, fields: HashSet::new(), out };
    tu.visit(&mut r);
}

struct Renamer<'a, 'o> {
    names: HashSet<&'a str>,
    prefix: &'a str,
    /// The spans of the identifiers that are field names (seen at their parent, before them).
    fields: HashSet<(usize, usize)>,
    out: &'o mut Vec<Edit>,
}

impl Renamer<'_, '_> {
    fn rename(&mut self, name: &str, at: Option<(usize, usize)>) {
        let Some(at) = at else { return };
        if self.names.contains(name) && !self.fields.contains(&at) {
            self.out.push(Edit::replace(at.0, at.1, format!("{}_{name}", self.prefix)));
        }
    }
}

impl Visitor for Renamer<'_, '_> {
    fn visit_expr(&mut self, e: &ast::Expr) -> Visit {
        if let ast::ExprData::Dot(_, field) = &**e {
            self.fields.extend(span(field));
        }
        Visit::Children
    }

    fn visit_struct_field_specifier(&mut self, f: &ast::StructFieldSpecifier) -> Visit {
        self.fields.extend(f.identifiers.iter().filter_map(|i| span(&i.ident)));
        Visit::Children
    }

    fn visit_block(&mut self, _: &ast::Block) -> Visit {
        // Refused by the checks; its fields are not the shader's names.
        Visit::Parent
    }

    fn visit_identifier(&mut self, i: &ast::Identifier) -> Visit {
        self.rename(i.0.as_str(), span(i));
        Visit::Children
    }

    fn visit_type_name(&mut self, t: &ast::TypeName) -> Visit {
        self.rename(t.0.as_str(), span(t));
        Visit::Children
    }
}
