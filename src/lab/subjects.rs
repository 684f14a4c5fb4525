//! The BRDFs a command runs on, read from the files it is given: a BRDF file (`[brdf]`), a
//! scene's BRDF materials, a BRDF Explorer `.brdf` file or a MERL `.binary` table, once per
//! combination of `--set` values. Shared by `explore` (and so `fit`'s reports) and `energy`,
//! which explore in turn draws in its report.
use crate::models::{Brdf, Shading};
use crate::scene::setting::{self, Setting};
use crate::{Error, Result};
use std::path::Path;

/// One BRDF to draw, with the name its plots give it.
#[derive(Clone, Debug)]
pub struct Subject {
    pub name: String,
    pub brdf: Brdf,
}

fn setting_error(path: &Path, message: String) -> Error {
    Error::Setting { file: path.to_path_buf(), message }
}

/// The subjects of one file, once per combination of `sets` (keys relative to the BRDF: `m`
/// means `brdf.m`, or `brdf.params.m` for a `.brdf` file; a scene's keys are full paths).
pub fn load(path: &Path, sets: &[Setting]) -> Result<Vec<Subject>> {
    let explorer = path.extension().is_some_and(|e| e == "brdf");
    // A .brdf file is named with its extension (disney.brdf beside a disney.toml are two
    // subjects) and read through a `[brdf]` table of its own, its sliders under `params`.
    let measured = path.extension().is_some_and(|e| e == "binary");
    let (text, stem) = if explorer || measured {
        let abs = std::fs::canonicalize(path).map_err(|e| Error::io(path, e))?;
        let file = toml::Value::String(abs.display().to_string());
        // A MERL table likewise (model = "measured"), its keys (`lookup`) in the table itself.
        let model = if explorer { "model = \"explorer\"" } else { "model = \"measured\"" };
        let params = if explorer { "[brdf.params]\n" } else { "" };
        (format!("[brdf]\n{model}\nfile = {file}\n{params}"), path.file_name())
    } else {
        (crate::base::fsutil::read_input_text(path, 1 << 20).map_err(|e| Error::io(path, e))?, path.file_stem())
    };
    let stem = stem.map_or_else(|| "brdf".to_string(), |s| s.to_string_lossy().into_owned());
    let doc: toml::Table = toml::from_str(&text).map_err(|e| setting_error(path, e.to_string()))?;
    let scene = doc.contains_key("materials");
    let mut out = Vec::new();
    for combo in setting::grid(sets) {
        let mut d = doc.clone();
        let mut label = String::new();
        for (key, v) in &combo {
            let full = match (scene, explorer, key.starts_with("brdf.")) {
                (true, ..) | (false, _, true) => key.clone(),
                (false, true, false) => format!("brdf.params.{key}"),
                (false, false, false) => format!("brdf.{key}"),
            };
            setting::apply(&mut d, &full, v).map_err(|m| setting_error(path, format!("--set {m}")))?;
            let shown = sets.iter().find(|s| s.key == *key).map_or_else(|| setting::show(v), |s| setting::show_among(v, &s.values));
            label.push_str(&format!(" {key}={shown}"));
        }
        let text = toml::to_string(&d).map_err(|e| setting_error(path, e.to_string()))?;
        if scene {
            let s = crate::scene::Scene::parse(&text, path).map_err(|e| setting::blame(e, &combo))?;
            for m in &s.materials {
                if let Shading::Brdf { brdfs } = &m.shading {
                    out.extend(brdfs.iter().map(|b| Subject { name: format!("{}/{}{label}", m.name, b.label()), brdf: b.clone() }));
                }
            }
        } else {
            let brdf = crate::scene::parse_brdf(&text, path).map_err(|e| setting::blame(e, &combo))?;
            out.push(Subject { name: format!("{stem}{label}"), brdf });
        }
    }
    non_empty(path, out)
}

fn non_empty(path: &Path, out: Vec<Subject>) -> Result<Vec<Subject>> {
    if out.is_empty() {
        return Err(setting_error(path, "no BRDF to explore: the scene has no material with shading = \"brdf\"".into()));
    }
    Ok(out)
}
