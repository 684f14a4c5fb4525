//! The model, key, sampler and guard tables of docs/models.md, written from the declarations
//! (`shadelab models --markdown`; tests/cli.rs keeps docs/models.md's copy, and the README's
//! copy of the first table, equal to it).
use super::guards;
use super::registry::{short, Kind, Role};
use super::MODELS;
use std::fmt::Write;

/// The three tables as markdown.
pub fn markdown() -> String {
    let mut s = String::new();
    let _ = writeln!(s, "| model | role | summary | unit |");
    let _ = writeln!(s, "|---|---|---|---|");
    for m in MODELS {
        let role = match m.role {
            Role::Brdf => format!("`model = \"{}\"` in a `brdf` material", m.name),
            Role::Shading => format!("`shading = \"{}\"`", m.name),
        };
        let unit = m.builtin().map_or("", |b| b.glsl.0.trim_end_matches(".glsl"));
        let _ = writeln!(s, "| {} | {role} | {} | `src/models/{unit}/` |", m.id, m.summary);
    }
    let _ = writeln!(s, "\n| model | key | kind | default | accepted | meaning |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for m in MODELS {
        for p in m.params {
            let (kind, accepted) = match p.kind {
                Kind::Color => ("colour", format!("components {}..={} ({})", short(p.min), short(p.max), p.why)),
                Kind::Range => ("range quantity", p.interval()),
                Kind::Shape => ("shape quantity", p.interval()),
                Kind::Enum(names) => ("choice", names.iter().map(|n| format!("\"{n}\"")).collect::<Vec<_>>().join(" or ")),
                Kind::Bool => ("bool", "true or false (0/1)".to_string()),
                Kind::Int => ("integer", String::new()),
            };
            let default = p.default_text().unwrap_or_else(|| "required".into());
            let _ = writeln!(s, "| {} | `{}` | {kind} | {default} | {} | {} |", m.id, p.key, accepted.replace('|', "\\|"), p.doc);
        }
    }
    let _ = writeln!(s, "\n| model | importance sampler |");
    let _ = writeln!(s, "|---|---|");
    for m in MODELS {
        let _ = writeln!(s, "| {} | {} |", m.id, sampler_line(m).replace('|', "\\|"));
    }
    let _ = writeln!(s, "\n| guard | threshold | where and why |");
    let _ = writeln!(s, "|---|---|---|");
    for g in guards::all() {
        let _ = writeln!(s, "| `{}` | {} | {} |", g.name, threshold(g.value), g.why.replace('|', "\\|"));
    }
    s
}

/// "sampler: LOBE" (the model's `Sampler`), or that it has none because it is not a BRDF.
pub fn sampler_line(m: &super::registry::Model) -> String {
    match m.sampler() {
        Some(s) => format!("sampler: {}", s.lobe),
        None if m.role == Role::Shading => "no sampler (not a BRDF)".into(),
        None => "no sampler".into(),
    }
}

/// 2^-20 (9.54e-7) for powers of two below 1, the value otherwise.
fn threshold(x: f64) -> String {
    let e = x.log2();
    if x < 1.0 && e == e.round() {
        format!("2^{} ({:.3})", e as i64, Sci(x))
    } else {
        short(x)
    }
}

struct Sci(f64);
impl std::fmt::Display for Sci {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let s = format!("{:.*e}", f.precision().unwrap_or(3) - 1, self.0);
        f.write_str(&s)
    }
}

/// `shadelab models --json`: one object per model, with the keys `describe` prints (default
/// as numbers, null where the key is required) and the guards.
pub fn json() -> serde_json::Value {
    use serde_json::json;
    // JSON has no infinity: an unbounded end is the string "inf", as compare's JSON writes it.
    let num = |x: f64| if x.is_finite() { json!(x) } else { json!(if x > 0.0 { "inf" } else { "-inf" }) };
    let model = |m: &super::registry::Model| {
        let params: Vec<_> = m
            .params
            .iter()
            .map(|p| {
                let (kind, choices): (&str, &[&str]) = match p.kind {
                    Kind::Color => ("colour", &[]),
                    Kind::Range => ("range", &[]),
                    Kind::Shape => ("shape", &[]),
                    Kind::Enum(names) => ("choice", names),
                    Kind::Bool => ("bool", &[]),
                    Kind::Int => ("int", &[]),
                };
                json!({ "key": p.key, "kind": kind, "default": p.default, "default_text": p.default_text(), "min": num(p.min), "max": num(p.max),
                    "zero_allowed": p.zero, "choices": choices, "accepted": p.interval(), "doc": p.doc })
            })
            .collect();
        let guards: Vec<_> = m.guards.iter().map(|g| json!({ "name": g.name, "value": g.value, "why": g.why })).collect();
        let role = if m.role == Role::Brdf { "model" } else { "shading" };
        json!({ "role": role, "name": m.name, "id": m.id, "summary": m.summary,
            "stress": m.stress.iter().map(|s| s.id).collect::<Vec<_>>(), "params": params, "guards": guards })
    };
    serde_json::Value::Array(MODELS.iter().map(|m| model(m)).collect())
}
