//! One self-contained HTML page from a report's markdown: tables and text through
//! pulldown-cmark, every image beside the report embedded as a data: URI, so that the page
//! opens offline, alone, in any browser.
use crate::{Error, Result};
use base64::Engine;
use pulldown_cmark::{html, Event, Options, Parser, Tag};
use std::path::Path;

const STYLE: &str = "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:13px;display:block;overflow-x:auto;max-width:100%}\
td,th{border:1px solid #ccc;padding:3px 7px}th{background:#f2f2f2}td[style*=right],th[style*=right],td:first-child{white-space:nowrap}\
tr:nth-child(even) td{background:#fafafa}img{max-width:100%;display:block;margin:0.5em 0 1.5em}code{background:#f4f4f4;padding:0 3px}";

/// The page as a string: `markdown` rendered, images read from `dir` (a missing image is an
/// error: the page would show a hole). The markdown holds file names and other user strings
/// as they are, so nothing in it becomes live HTML: raw HTML is shown as escaped text, a link
/// goes nowhere unless it is relative or http(s), and only an image named by a plain file name
/// (one beside the report, as every report writes them) is embedded; any other has no source
/// (the page reads nothing else, on or off line).
pub fn page(title: &str, markdown: &str, dir: &Path) -> Result<String> {
    let mut events = Vec::new();
    for ev in Parser::new_ext(markdown, Options::ENABLE_TABLES) {
        events.push(match ev {
            Event::Html(raw) | Event::InlineHtml(raw) => Event::Html(escape(&raw).into()),
            Event::Start(Tag::Image { link_type, dest_url, title, id }) => {
                let dest_url = if beside(&dest_url) {
                    let path = dir.join(dest_url.as_ref());
                    let bytes = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
                    format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes)).into()
                } else {
                    "".into()
                };
                Event::Start(Tag::Image { link_type, dest_url, title, id })
            }
            Event::Start(Tag::Link { link_type, dest_url, title, id }) if !harmless(&dest_url) => {
                Event::Start(Tag::Link { link_type, dest_url: "".into(), title, id })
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

/// The one HTML escape of generated pages: text safe in element content and in quoted
/// attributes alike.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A plain file name of the report's folder: no folder part, no scheme, not hidden (nor `..`).
fn beside(url: &str) -> bool {
    !url.is_empty() && !url.starts_with('.') && !url.contains(['/', '\\', ':'])
}

/// A URL without a scheme (browsers drop tabs and newlines inside one, so any ':' counts) or
/// an http(s) one: never `javascript:` or `data:` in a link.
fn harmless(url: &str) -> bool {
    let lower = url.trim_start().to_ascii_lowercase();
    !url.contains(':') || lower.starts_with("http://") || lower.starts_with("https://")
}

/// Writes the page to `path` (atomically).
pub fn write(path: &Path, title: &str, markdown: &str, dir: &Path) -> Result<()> {
    let html = page(title, markdown, dir)?;
    crate::base::fsutil::write_atomic(path, html.as_bytes()).map_err(|e| Error::io(path, e))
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

    #[test]
    fn numeric_columns_are_the_cells_kept_on_one_line() {
        // The nowrap rule selects right-aligned cells by the style pulldown-cmark writes for
        // `---:` columns; a table wider than the page scrolls instead of wrapping 5.04e-7.
        let p = page("t", "| scene | err |\n|---|---:|\n| a-b.toml | 5.04e-7 |\n", Path::new(".")).unwrap();
        assert!(p.contains("<td style=\"text-align: right\">5.04e-7</td>"), "{p}");
        assert!(STYLE.contains("td[style*=right],th[style*=right],td:first-child{white-space:nowrap}"));
        assert!(STYLE.contains("table{") && STYLE.contains("overflow-x:auto"));
    }

    #[test]
    fn user_strings_never_become_live_html() {
        let dir = std::env::temp_dir().join(format!("shadelab-html-live-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let md = "| <img src=x onerror=alert(1)> | b |\n|---|---|\n| <script>x</script> | [a](javascript:alert(1)) |\n\n\
<div onclick=\"y\">block</div>\n\n[t](java&#9;script:z) <javascript:alert(2)> [ok](#here) ![i](/etc/hostname)\n";
        let p = page("<b>", md, &dir).unwrap();
        for live in ["<img src=x", "<script", "<div", "href=\"java", "<b>", "src=\"/etc"] {
            assert!(!p.contains(live), "{live} in {p}");
        }
        assert!(p.contains("&lt;img src=x onerror=alert(1)&gt;") && p.contains("&lt;div onclick=&quot;y&quot;&gt;"), "{p}");
        assert!(p.contains("href=\"#here\""), "{p}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
