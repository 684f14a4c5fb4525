//! The house rules of docs/architecture.md, read from the source: each top-level module of the
//! library is a layer and imports only from layers below it; no two rooms of one folder import
//! each other in a circle; no function over 80 lines; no file over 600 lines. The drawing of
//! the imports in docs/architecture.md is the one the source has.
//!
//! Test code (`#[cfg(test)]` modules, `tests.rs` files) is exempt from the layers: a test may
//! borrow a helper from anywhere.
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first. A module may import from a module of a lower layer only.
const LAYERS: &[&[&str]] = &[
    &["error"],
    &["base"],
    &["vk"],
    &["models"],
    &["scene"],
    &["imageio"],
    &["cpu", "figure"],
    &["pass"],
    &["eval"],
    &["lab"],
    &["report"],
];

const MAX_FN_LINES: usize = 80;
const MAX_FILE_LINES: usize = 600;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The source with comments removed and string and character literals emptied, newlines kept:
/// braces and paths in it are code.
fn code_only(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        let rest = &src[i..];
        if rest.starts_with("//") {
            let end = rest.find('\n').unwrap_or(rest.len());
            i += end;
        } else if rest.starts_with("/*") {
            let end = rest.find("*/").map_or(rest.len(), |e| e + 2);
            out.extend(rest[..end].chars().filter(|&c| c == '\n'));
            i += end;
        } else if let Some(len) = raw_string_len(rest) {
            out.push_str("\"\"");
            out.extend(rest[..len].chars().filter(|&c| c == '\n'));
            i += len;
        } else if b[i] == b'"' {
            let mut j = i + 1;
            while j < b.len() && b[j] != b'"' {
                j += if b[j] == b'\\' { 2 } else { 1 };
            }
            out.push_str("\"\"");
            out.extend(src[i..(j + 1).min(b.len())].chars().filter(|&c| c == '\n'));
            i = j + 1;
        } else if let Some(len) = char_literal_len(rest) {
            out.push_str("' '");
            i += len;
        } else {
            let c = rest.chars().next().unwrap();
            out.push(c);
            i += c.len_utf8();
        }
    }
    out
}

/// `r"..."`, `r#"..."#`, `br"..."`: the literal's length in bytes.
fn raw_string_len(s: &str) -> Option<usize> {
    let body = s.strip_prefix("br").or_else(|| s.strip_prefix('r'))?;
    let hashes = body.len() - body.trim_start_matches('#').len();
    let after = body[hashes..].strip_prefix('"')?;
    let close = format!("\"{}", "#".repeat(hashes));
    let end = after.find(&close)?;
    Some(s.len() - after.len() + end + close.len())
}

/// `'x'`, `'\n'`, `'\u{7f}'` (not a lifetime `'a`): the literal's length in bytes.
fn char_literal_len(s: &str) -> Option<usize> {
    let body = s.strip_prefix('\'')?;
    if let Some(esc) = body.strip_prefix('\\') {
        let end = esc.find('\'')?;
        return (end <= 10).then_some(end + 3);
    }
    let c = body.chars().next()?;
    body[c.len_utf8()..].starts_with('\'').then_some(c.len_utf8() + 2)
}

/// The code with every `#[cfg(test)]` item (a module or a function) cut out.
fn without_tests(code: &str) -> String {
    let mut out = code.to_string();
    while let Some(at) = out.find("#[cfg(test)]") {
        let open = match out[at..].find('{') {
            Some(o) => at + o,
            None => break,
        };
        let semi = out[at..].find(';').map(|s| at + s);
        let end = if semi.is_some_and(|s| s < open) { semi.unwrap() + 1 } else { matching_brace(&out, open) + 1 };
        out.replace_range(at..end, "");
    }
    out
}

fn matching_brace(code: &str, open: usize) -> usize {
    let mut depth = 0usize;
    for (i, c) in code[open..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return open + i;
                }
            }
            _ => {}
        }
    }
    code.len() - 1
}

/// The module path of a library file: src/a/b.rs and src/a/b/mod.rs are ["a", "b"].
fn module_of(file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(root().join("src")).unwrap();
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        parts.push(stem.to_string());
    }
    parts
}

/// The library's files with their module paths (the binary and its CLI modules are outside the
/// layers: they may use everything).
fn library_files() -> Vec<(PathBuf, Vec<String>)> {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    files
        .into_iter()
        .filter(|f| {
            let m = module_of(f);
            !matches!(m.first().map(String::as_str), Some("main" | "bin" | "cli"))
        })
        .map(|f| {
            let m = module_of(&f);
            (f, m)
        })
        .collect()
}

fn is_test_file(file: &Path) -> bool {
    let name = file.file_name().unwrap().to_string_lossy();
    name == "tests.rs" || name.ends_with("_tests.rs")
}

/// Every module path the file's non-test code names: `crate::a::b` as ["a", "b"], `super::x`
/// resolved against the file's own module.
fn references(file: &Path, module: &[String]) -> Vec<Vec<String>> {
    let code = without_tests(&code_only(&std::fs::read_to_string(file).unwrap()));
    let mut refs = Vec::new();
    let bytes = code.as_bytes();
    for (at, _) in code.match_indices("crate::").chain(code.match_indices("super::")) {
        if at > 0 && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_' || bytes[at - 1] == b':') {
            continue;
        }
        let path: Vec<String> = code[at..]
            .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .next()
            .unwrap()
            .split("::")
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect();
        let mut resolved: Vec<String> = if path[0] == "crate" { Vec::new() } else { module.to_vec() };
        for seg in if path[0] == "crate" { &path[1..] } else { &path[..] } {
            if seg == "super" {
                resolved.pop();
            } else {
                resolved.push(seg.clone());
            }
        }
        if !resolved.is_empty() {
            refs.push(resolved);
        }
    }
    refs
}

fn layer_of(top: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&top))
}

/// The crate root re-exports `Error` and `Result` from `error`.
fn top_of(path: &[String]) -> String {
    match path[0].as_str() {
        "Error" | "Result" => "error".to_string(),
        t => t.to_string(),
    }
}

struct Graph {
    /// (from, to) top-level modules, with the files that make the edge.
    top: BTreeMap<(String, String), BTreeSet<String>>,
    /// Per folder: (from room, to room) edges between its second-level modules.
    rooms: BTreeMap<String, BTreeSet<(String, String)>>,
}

fn graph() -> Graph {
    let mut g = Graph { top: BTreeMap::new(), rooms: BTreeMap::new() };
    for (file, module) in library_files() {
        if module.is_empty() || is_test_file(&file) {
            continue;
        }
        let rel = file.strip_prefix(root()).unwrap().display().to_string();
        for r in references(&file, &module) {
            let (from, to) = (module[0].clone(), top_of(&r));
            if from != to {
                g.top.entry((from, to)).or_default().insert(rel.clone());
            } else if module.len() >= 2 && r.len() >= 2 && module[1] != r[1] {
                g.rooms.entry(from).or_default().insert((module[1].clone(), r[1].clone()));
            }
        }
    }
    g
}

#[test]
fn every_top_level_module_has_a_layer() {
    let missing: Vec<_> = library_files()
        .iter()
        .filter_map(|(_, m)| m.first().cloned())
        .filter(|t| layer_of(t).is_none())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    assert!(missing.is_empty(), "modules with no layer in LAYERS (and docs/architecture.md): {missing:?}");
}

#[test]
fn no_import_runs_up_a_layer() {
    let up: Vec<String> = graph()
        .top
        .iter()
        .filter(|((from, to), _)| match (layer_of(from), layer_of(to)) {
            (Some(a), Some(b)) => b >= a,
            _ => false,
        })
        .map(|((from, to), files)| format!("{from} -> {to} ({})", files.iter().cloned().collect::<Vec<_>>().join(", ")))
        .collect();
    assert!(up.is_empty(), "imports from a module to one of its own layer or above:\n{}", up.join("\n"));
}

/// A circle among the rooms of one folder, if any: depth-first search for a back edge.
fn circle(edges: &BTreeSet<(String, String)>) -> Option<Vec<String>> {
    fn visit(n: &str, edges: &BTreeSet<(String, String)>, stack: &mut Vec<String>, done: &mut BTreeSet<String>) -> Option<Vec<String>> {
        if let Some(at) = stack.iter().position(|s| s == n) {
            let mut c = stack[at..].to_vec();
            c.push(n.to_string());
            return Some(c);
        }
        if done.contains(n) {
            return None;
        }
        stack.push(n.to_string());
        for (_, to) in edges.iter().filter(|(f, _)| f == n) {
            if let Some(c) = visit(to, edges, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    edges.iter().find_map(|(n, _)| visit(n, edges, &mut Vec::new(), &mut done))
}

#[test]
fn no_two_rooms_of_a_folder_import_each_other_in_a_circle() {
    let circles: Vec<String> =
        graph().rooms.iter().filter_map(|(folder, edges)| circle(edges).map(|c| format!("{folder}: {}", c.join(" -> ")))).collect();
    assert!(circles.is_empty(), "import circles:\n{}", circles.join("\n"));
}

/// Each `fn` item's length in lines, from its signature to its closing brace.
fn functions(code: &str) -> Vec<(usize, String, usize)> {
    let mut found = Vec::new();
    let mut offset = 0;
    for line in code.split_inclusive('\n') {
        let t = line.trim_start();
        let t = t.strip_prefix("pub(crate) ").or_else(|| t.strip_prefix("pub(super) ")).or_else(|| t.strip_prefix("pub ")).unwrap_or(t);
        let t = t.strip_prefix("const ").unwrap_or(t);
        let t = t.strip_prefix("unsafe ").unwrap_or(t);
        if let Some(rest) = t.strip_prefix("fn ") {
            let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            let start_line = code[..offset].matches('\n').count() + 1;
            let sig_end = code[offset..].find(['{', ';']).map(|i| offset + i);
            if let Some(open) = sig_end.filter(|&i| code.as_bytes()[i] == b'{') {
                let close = matching_brace(code, open);
                let end_line = code[..close].matches('\n').count() + 1;
                found.push((start_line, name, end_line - start_line + 1));
            }
        }
        offset += line.len();
    }
    found
}

fn all_sources() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in ["src", "tests", "benches", "examples"] {
        rust_files(&root().join(dir), &mut files);
    }
    rust_files(&root().join("fuzz/fuzz_targets"), &mut files);
    files.push(root().join("build.rs"));
    files
}

#[test]
fn no_function_is_longer_than_80_lines() {
    let mut long = Vec::new();
    for file in all_sources() {
        let code = code_only(&std::fs::read_to_string(&file).unwrap());
        for (line, name, len) in functions(&code) {
            if len > MAX_FN_LINES {
                long.push(format!("{}:{line} fn {name}: {len} lines", file.strip_prefix(root()).unwrap().display()));
            }
        }
    }
    assert!(long.is_empty(), "functions over {MAX_FN_LINES} lines:\n{}", long.join("\n"));
}

#[test]
fn no_file_is_longer_than_600_lines() {
    let long: Vec<String> = all_sources()
        .iter()
        .map(|f| (f, std::fs::read_to_string(f).unwrap().lines().count()))
        .filter(|(_, n)| *n > MAX_FILE_LINES)
        .map(|(f, n)| format!("{}: {n} lines", f.strip_prefix(root()).unwrap().display()))
        .collect();
    assert!(long.is_empty(), "files over {MAX_FILE_LINES} lines:\n{}", long.join("\n"));
}

/// The mermaid drawing of the layers' imports, as docs/architecture.md holds it.
fn drawing(g: &Graph) -> String {
    let mut s = String::from("```mermaid\nflowchart BT\n");
    for ((from, to), _) in g.top.iter() {
        s.push_str(&format!("  {from} --> {to}\n"));
    }
    s.push_str("```\n");
    s
}

#[test]
fn the_drawing_in_architecture_md_is_the_sources() {
    let doc = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    let want = drawing(&graph());
    let (start, end) = ("<!-- imports: generated by tests/architecture.rs -->\n", "<!-- end imports -->");
    let got = doc.split_once(start).and_then(|(_, rest)| rest.split_once(end)).map(|(d, _)| d);
    assert_eq!(got, Some(want.as_str()), "docs/architecture.md's drawing between `{}` and `{end}` should read:\n{want}", start.trim_end());
}

#[test]
fn the_checker_sees_what_it_should() {
    let src = "fn a() {\n    let s = \"}{\";\n    let c = '{';\n    // }\n}\n#[cfg(test)]\nmod tests {\n    use crate::lab::x;\n}\nuse crate::models::y;\n";
    let code = code_only(src);
    assert_eq!(functions(&code), vec![(1, "a".to_string(), 5)]);
    let t = without_tests(&code);
    assert!(!t.contains("crate::lab") && t.contains("crate::models::y"));
    let edges: BTreeSet<_> = [("a", "b"), ("b", "c"), ("c", "a")].iter().map(|(x, y)| (x.to_string(), y.to_string())).collect();
    assert!(circle(&edges).is_some());
    let tree: BTreeSet<_> = [("a", "b"), ("b", "c"), ("a", "c")].iter().map(|(x, y)| (x.to_string(), y.to_string())).collect();
    assert!(circle(&tree).is_none());
}
