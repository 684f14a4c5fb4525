//! One self-contained HTML page from a report's markdown: tables and text through
//! pulldown-cmark, every image beside the report embedded as a data: URI, so that the page
//! opens offline, alone, in any browser.
use crate::{Error, Result};
use base64::Engine;
use pulldown_cmark::{html, Event, Options, Parser, Tag};
use std::path::Path;

const STYLE: &str = "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:13px}td,th{border:1px solid #ccc;padding:3px 7px}th{background:#f2f2f2}\
tr:nth-child(even) td{background:#fafafa}img{max-width:100%;display:block;margin:0.5em 0 1.5em}code{background:#f4f4f4;padding:0 3px}";

/// The page as a string: `markdown` rendered, images read from `dir` (a missing image is an
/// error: the page would show a hole).
pub fn page(title: &str, markdown: &str, dir: &Path) -> Result<String> {
    let mut events = Vec::new();
    for ev in Parser::new_ext(markdown, Options::ENABLE_TABLES) {
        events.push(match ev {
            Event::Start(Tag::Image { link_type, dest_url, title, id }) if !dest_url.contains(':') => {
                let path = dir.join(dest_url.as_ref());
                let bytes = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
                let uri = format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes));
                Event::Start(Tag::Image { link_type, dest_url: uri.into(), title, id })
            }
            other => other,
        });
    }
    let mut body = String::new();
    html::push_html(&mut body, events.into_iter());
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head>\n<body>\n{body}</body></html>\n",
        escape(title)
    ))
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Writes the page to `path` (atomically).
pub fn write(path: &Path, title: &str, markdown: &str, dir: &Path) -> Result<()> {
    let html = page(title, markdown, dir)?;
    crate::fsutil::write_atomic(path, html.as_bytes()).map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_are_embedded_and_tables_rendered() {
        let dir = std::env::temp_dir().join(format!("shadelab-html-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        image::RgbImage::from_pixel(2, 2, image::Rgb([9, 9, 9])).save(dir.join("a.png")).unwrap();
        let p = page("t <1>", "| a | b |\n|---|---|\n| 1 | 2 |\n\n![cap](a.png)\n", &dir).unwrap();
        assert!(p.contains("<table>") && p.contains("<td>2</td>"));
        assert!(p.contains("src=\"data:image/png;base64,iVBORw0KGgo"), "{p}");
        assert!(p.contains("<title>t &lt;1&gt;</title>"));
        assert!(page("t", "![x](missing.png)", &dir).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
