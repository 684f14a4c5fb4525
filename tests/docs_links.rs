//! The README and the pages of docs/ link each other and their pictures by relative paths: every
//! link must name a file that exists and, where it names a heading (`page.md#anchor`), a heading
//! that page has. The generated reports under docs/*/ are left to their generators.
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and docs/*.md.
fn pages() -> Vec<PathBuf> {
    let mut v = vec![root().join("README.md")];
    for e in std::fs::read_dir(root().join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            v.push(p);
        }
    }
    v
}

/// The targets of `[text](target)` outside code blocks, web addresses left out.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut code = false;
    for line in text.lines() {
        if line.starts_with("```") {
            code = !code;
        }
        if code {
            continue;
        }
        for part in line.split("](").skip(1) {
            let target = part.split([')', ' ']).next().unwrap_or("");
            if !target.is_empty() && !target.starts_with("http") {
                out.push(target.to_string());
            }
        }
    }
    out
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens.
fn anchors(text: &str) -> Vec<String> {
    let mut code = false;
    let mut v = Vec::new();
    for line in text.lines() {
        if line.starts_with("```") {
            code = !code;
        } else if !code && line.starts_with('#') {
            let h = line.trim_start_matches('#').trim().to_lowercase();
            v.push(h.chars().filter(|c| c.is_alphanumeric() || *c == '-' || *c == '_' || *c == ' ').collect::<String>().replace(' ', "-"));
        }
    }
    v
}

#[test]
fn every_relative_link_of_the_readme_and_docs_resolves() {
    let mut bad = Vec::new();
    let pages = pages();
    assert!(pages.len() > 5, "README.md and the pages of docs/");
    for page in &pages {
        let text = std::fs::read_to_string(page).unwrap();
        for link in links(&text) {
            let (path, anchor) = link.split_once('#').unwrap_or((&link, ""));
            let target = if path.is_empty() { page.clone() } else { page.parent().unwrap().join(path) };
            if !target.exists() {
                bad.push(format!("{}: {link}: no such file", page.display()));
            } else if !anchor.is_empty() && !anchors(&std::fs::read_to_string(&target).unwrap()).iter().any(|a| a == anchor) {
                bad.push(format!("{}: {link}: no such heading", page.display()));
            }
        }
    }
    assert!(bad.is_empty(), "broken links:\n{}", bad.join("\n"));
}

#[test]
fn anchors_and_links_are_read_as_github_does() {
    // The property the link test rests on: a heading's anchor is found, a code block's '#' is not.
    let page = "# The models, keys\n```toml\n# not a heading\n```\nsee [x](a.md#the-models-keys) and [w](https://e.org)\n";
    assert_eq!(anchors(page), vec!["the-models-keys".to_string()]);
    assert_eq!(links(page), vec!["a.md#the-models-keys".to_string()]);
}
