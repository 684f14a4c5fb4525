//! What `energy` tabulates: a built-in BRDF by name in its white-furnace setting (F0 = 1 or
//! Fresnel off, albedo 1, diffuse off), or a BRDF Explorer `.brdf` file at its sliders'
//! defaults; `--set` changes either; the parameter the table runs over and its range. A MERL
//! `.binary` table has no parameter: its table is E(mu) alone, one row.
use crate::models::{Brdf, Kind, Model, Param, Role, MODELS};
use crate::scene::setting::{self, Setting};
use crate::{Error, Result};
use std::path::Path;

/// One BRDF to tabulate, the key of its roughness-like parameter and where it is packed
/// (None: a MERL table, which has none; `offset` is then unused).
#[derive(Clone, Debug)]
pub struct Subject {
    pub name: String,
    pub brdf: Brdf,
    pub param: Option<Param>,
    pub offset: usize,
}

/// The white-furnace values of the built-in microfacet models: nothing but the specular lobe,
/// its Fresnel term 1. Keys a model lacks are left to its defaults.
pub const FURNACE: &[(&str, &[(&str, &str)])] = &[
    ("ggx", &[("kd", "0.0"), ("ks", "1.0"), ("fresnel", "false")]),
    ("cook-torrance", &[("albedo", "[1.0, 1.0, 1.0]"), ("r0", "1.0"), ("denominator", "4.0")]),
    ("disney", &[("base_color", "[1.0, 1.0, 1.0]"), ("metallic", "1.0"), ("clearcoat", "0.0"), ("sheen", "0.0")]),
];

/// Names a roughness-like parameter goes by, most specific first (lower case).
pub const ROUGH_NAMES: [&str; 6] = ["roughness", "alpha", "alphag", "m", "rough", "sigma"];

fn error(subject: &str, message: String) -> Error {
    Error::Setting { file: subject.into(), message }
}

/// The subject of one MODEL|FILE.brdf argument with `sets` applied and its parameter `param`
/// (None: the model's roughness-like one).
pub fn load(subject: &str, sets: &[Setting], param: Option<&str>) -> Result<Subject> {
    if let Some(s) = sets.iter().find(|s| s.values.len() != 1) {
        return Err(error(subject, format!("--set {}: one value per key (the table's parameter runs over --range)", s.key)));
    }
    let path = Path::new(subject);
    if path.extension().is_some_and(|e| e == "binary") {
        return table(subject, sets, param);
    }
    let (name, brdf) = if path.extension().is_some_and(|e| e == "brdf") {
        let mut v = crate::lab::subjects::load(path, sets)?;
        let s = v.pop().ok_or_else(|| error(subject, "no BRDF in the file".into()))?;
        (s.name, s.brdf)
    } else {
        builtin(subject, sets)?
    };
    let (offset, p) = find_param(brdf.model, param).map_err(|m| error(subject, m))?;
    Ok(Subject { name, brdf, param: Some(*p), offset })
}

/// A MERL table at its default (trilinear) lookup: no parameter to run over, no key to set.
fn table(subject: &str, sets: &[Setting], param: Option<&str>) -> Result<Subject> {
    let none = "a MERL table has no parameter: its table is E(mu) alone, one row";
    if let Some(k) = param {
        return Err(error(subject, format!("--param {k}: {none}")));
    }
    if let Some(s) = sets.first() {
        return Err(error(subject, format!("--set {}: {none}, tabulated as read (trilinear lookup)", s.key)));
    }
    let brdf = crate::scene::load_brdf(Path::new(subject))?;
    let name = Path::new(subject).file_name().map_or_else(|| subject.to_string(), |n| n.to_string_lossy().into_owned());
    Ok(Subject { name, brdf, param: None, offset: 0 })
}

/// The parameter `wanted` of `model` (None: its roughness-like one), a number.
pub fn find_param<'m>(model: &'m Model, wanted: Option<&str>) -> std::result::Result<(usize, &'m Param), String> {
    let keys = model.keys().join(", ");
    let found = match wanted {
        Some(k) => model.offset(k).ok_or_else(|| format!("--param {k}: {} has no such key (its keys: {keys})", model.id))?,
        None => ROUGH_NAMES
            .iter()
            .find_map(|n| model.params.iter().find(|p| p.key.eq_ignore_ascii_case(n)).and_then(|p| model.offset(p.key)))
            .ok_or_else(|| {
                format!(
                    "{} has no roughness-like parameter (none of {}): name one with --param (its keys: {keys})",
                    model.id,
                    ROUGH_NAMES.join(", ")
                )
            })?,
    };
    match found.1.kind {
        Kind::Range | Kind::Shape => Ok(found),
        _ => Err(format!("--param {}: not a number (a colour, flag or choice) and cannot be tabulated", found.1.key)),
    }
}

/// A built-in BRDF by its id in its white-furnace setting (`FURNACE`; a required key at the
/// stress suite's base value), then `sets`.
fn builtin(name: &str, sets: &[Setting]) -> Result<(String, Brdf)> {
    let brdfs: Vec<String> = MODELS.iter().filter(|m| m.role == Role::Brdf).map(|m| format!("\"{}\"", m.id)).collect();
    let Some(model) = MODELS.iter().find(|m| m.id == name && m.role == Role::Brdf) else {
        return Err(error(name, format!("unknown BRDF \"{name}\" (expected one of {}, or a .brdf file)", crate::models::or_list(&brdfs))));
    };
    let mut text = format!("[brdf]\nmodel = \"{}\"\n", model.name);
    let furnace = FURNACE.iter().find(|f| f.0 == model.id).map_or(&[][..], |f| f.1);
    for p in model.params {
        if let Some((_, v)) = furnace.iter().find(|f| f.0 == p.key) {
            text.push_str(&format!("{} = {v}\n", p.key));
        } else if p.default.is_none() {
            let base = model.stress.first().and_then(|s| s.base.iter().find(|b| b.0 == p.key)).map_or(&[0.5][..], |b| b.1);
            text.push_str(&format!("{} = {}\n", p.key, as_toml(p.kind, base)));
        }
    }
    let mut doc: toml::Table = toml::from_str(&text).map_err(|e| error(name, e.to_string()))?;
    let mut label = String::new();
    for s in sets {
        let full = if s.key.starts_with("brdf.") { s.key.clone() } else { format!("brdf.{}", s.key) };
        setting::apply(&mut doc, &full, &s.values[0]).map_err(|m| error(name, format!("--set {m}")))?;
        label.push_str(&format!(" {}={}", s.key, setting::show(&s.values[0])));
    }
    let text = toml::to_string(&doc).map_err(|e| error(name, e.to_string()))?;
    let combo: Vec<(String, toml::Value)> = sets.iter().map(|s| (s.key.clone(), s.values[0].clone())).collect();
    let brdf = crate::scene::parse_brdf(&text, Path::new(name)).map_err(|e| setting::blame(e, &combo))?;
    Ok((format!("{name}{label}"), brdf))
}

fn as_toml(kind: Kind, v: &[f64]) -> String {
    match kind {
        Kind::Color => format!("[{:?}, {:?}, {:?}]", v[0], v[1], v[2]),
        Kind::Bool => (v[0] != 0.0).to_string(),
        Kind::Enum(names) => format!("\"{}\"", names.get(v[0] as usize).copied().unwrap_or_default()),
        _ => format!("{:?}", v[0]),
    }
}

/// Refuses a range outside the parameter's bounds and a resolution of 0 or above `max_res`
/// (a subject without a parameter: the resolution alone; its range is not read).
pub fn validate(s: &Subject, range: (f64, f64), res: usize, max_res: usize) -> Result<()> {
    let bad = |m: String| Err(error(&s.name, m));
    if res == 0 || res > max_res {
        return bad(format!("--res {res}: expected 1..={max_res} cells per side"));
    }
    let (lo, hi) = range;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return bad(format!("--range {lo}..{hi}: expected LO..HI with LO < HI"));
    }
    let Some(p) = &s.param else { return Ok(()) };
    for x in [lo, hi] {
        if !p.soft && !p.accepts(x) {
            return bad(format!("--range {lo}..{hi}: {} = {x} is outside its bounds: {} {}", p.key, p.key, p.interval()));
        }
    }
    Ok(())
}
