//! Edits on the original text by byte span, applied in one pass so that comments, formatting
//! and line breaks stay where they were.
//!
//! Three kinds: a replacement of `[start, end)` (a renamed identifier, a retyped keyword, a
//! suffixed literal), and the two halves of a wrap, an insertion at a node's start (`open`) and
//! one at its end (`close`). At one byte offset the order is: closes (the innermost node's
//! first), then opens (the outermost node's first), then the replacement that starts there.

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Edit {
    pub start: usize,
    pub end: usize,
    pub text: String,
    kind: Kind,
    /// For an insertion, the other end of the wrapped node (orders nested wraps).
    other: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Close,
    Open,
    Replace,
}

impl Edit {
    /// `[start, end)` replaced by `text`.
    pub fn replace(start: usize, end: usize, text: impl Into<String>) -> Edit {
        Edit { start, end, text: text.into(), kind: Kind::Replace, other: end }
    }

    /// `before` inserted at `start` and `after` at `end`: the node `[start, end)` wrapped.
    pub fn wrap(start: usize, end: usize, before: &str, after: &str) -> [Edit; 2] {
        [
            Edit { start, end: start, text: before.into(), kind: Kind::Open, other: end },
            Edit { start: end, end, text: after.into(), kind: Kind::Close, other: start },
        ]
    }

    /// `text` inserted at `at`, before any other edit there.
    pub fn insert(at: usize, text: &str) -> Edit {
        Edit { start: at, end: at, text: text.into(), kind: Kind::Open, other: usize::MAX }
    }

    fn key(&self) -> (usize, Kind, std::cmp::Reverse<usize>) {
        // Closes: the node that starts last is the innermost; opens: the node that ends last is
        // the outermost. Both come first with the larger `other`.
        (self.start, self.kind, std::cmp::Reverse(self.other))
    }
}

/// `src` with `edits` applied. Replacements must not overlap (the passes that make them touch
/// disjoint tokens); an overlapping one is reported as an internal error.
pub fn apply(src: &str, mut edits: Vec<Edit>) -> Result<String, String> {
    edits.sort_by_key(Edit::key);
    edits.dedup();
    let mut out = String::with_capacity(src.len() + edits.len() * 8);
    let mut cursor = 0;
    for e in &edits {
        if e.start < cursor || e.end > src.len() || !src.is_char_boundary(e.start) || !src.is_char_boundary(e.end) {
            return Err(format!("internal error: overlapping edit at byte {} ({:?})", e.start, e.text));
        }
        out.push_str(&src[cursor..e.start]);
        out.push_str(&e.text);
        cursor = e.end;
    }
    out.push_str(&src[cursor..]);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_wraps_and_replacements_order() {
        // "a+b": the whole wrapped in f( ), a renamed to X and wrapped in g( ), b suffixed.
        let src = "a+b;";
        let mut e = vec![Edit::replace(0, 1, "X"), Edit::replace(2, 3, "b.0")];
        e.extend(Edit::wrap(0, 3, "f(", ")"));
        e.extend(Edit::wrap(0, 1, "g(", ")"));
        e.extend(Edit::wrap(2, 3, "h(", ")"));
        assert_eq!(apply(src, e).unwrap(), "f(g(X)+h(b.0));");
    }

    #[test]
    fn overlapping_replacements_are_an_error() {
        assert!(apply("abc", vec![Edit::replace(0, 2, "x"), Edit::replace(1, 3, "y")]).is_err());
    }
}
