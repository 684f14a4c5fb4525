//! A `.brdf` file as a model of the registry's kind (`model = "explorer"`): its parameters
//! become the model's keys (BRDF Explorer's slider range is a warning, not a bound), its GLSL
//! the model's code. Built once per file and process, and kept for the process's life (the
//! registry's models are `'static`).
use super::file::{BrdfFile, ParamKind};
use crate::models::{Body, Kind, Model, Param, Role};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Mutex;

fn leak<T>(t: T) -> &'static T {
    Box::leak(Box::new(t))
}
fn leak_str(s: &str) -> &'static str {
    Box::leak(s.to_string().into_boxed_str())
}

/// The files BRDF Explorer ships that are diagnostic views, not reflectance models (they show
/// angles, vectors, or compare two BRDFs).
pub const DIAGNOSTIC: [&str; 3] = ["showAngles.brdf", "showVectors.brdf", "compare.brdf"];

/// The model of `file`, built on first use (a file read again is the same model if its text is).
pub fn model(file: BrdfFile) -> &'static Model {
    static MODELS: Mutex<Option<HashMap<(PathBuf, String), &'static Model>>> = Mutex::new(None);
    let mut cache = MODELS.lock().unwrap_or_else(|p| p.into_inner());
    let key = (file.path.clone(), file.shader.clone());
    if let Some(m) = cache.get_or_insert_with(HashMap::new).get(&key) {
        return m;
    }
    let params: Vec<Param> = file
        .params
        .iter()
        .map(|p| {
            let key = leak_str(&p.name);
            let mut q = match &p.kind {
                ParamKind::Float { min, max, default } => {
                    Param::new(key, Kind::Shape, *min, *max, "BRDF Explorer's slider range", "").or(Box::leak(Box::new([*default])))
                }
                ParamKind::Bool { default } => Param::flag(key, "").or(Box::leak(Box::new([*default as u8 as f64]))),
                ParamKind::Color { default } => Param::color(key, "[r, g, b]").or(Box::leak(Box::new(*default))),
            };
            q.soft = matches!(p.kind, ParamKind::Float { .. });
            q
        })
        .collect();
    let stem = file.path.file_stem().map_or_else(|| "explorer".to_string(), |s| s.to_string_lossy().into_owned());
    let file: &'static BrdfFile = leak(file);
    let m: &'static Model = leak(Model {
        name: "explorer",
        id: leak_str(&stem),
        role: Role::Brdf,
        summary: leak_str(&format!("BRDF Explorer's {}", file.name())),
        params: Box::leak(params.into_boxed_slice()),
        body: Body::File(file),
        frame: true,
        guards: &[],
        stress: &[],
        reference: None,
    });
    cache.get_or_insert_with(HashMap::new).insert(key, m);
    m
}
