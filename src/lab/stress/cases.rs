//! The cases of a stress subject: its declared ones, then the parameter edges (both ends of
//! every bounded parameter's accepted interval, derived from the registry's `Param` bounds so
//! that every model gets them without listing them).
use super::{subject, Case};
use crate::models::registry::{short, Param};
use crate::models::{Instance, Kind, Model, Role, Shading};
use crate::pass::shadergen::EvalTarget;
use glam::DVec3;

/// The cases of a subject: its base ("default"), then its declared extremes, then its edge
/// cases (`edge_overrides`) that no declared case already covers with the same values. A
/// renderer's cases light it with colour `light` (1 unless the case sets it) and ambient
/// (0.2, 0.2, 0.4) times that.
pub fn cases(id: &str) -> Vec<Case> {
    let Some((model, stress)) = subject(id) else { return Vec::new() };
    let mut made: Vec<(Vec<f64>, f64, Case)> = Vec::new();
    let mut push = |label: String, set: Vec<(&str, &[f64])>| {
        let light = set.iter().find(|(k, _)| *k == "light").map_or(1.0, |(_, v)| v[0]);
        let set: Vec<(&str, &[f64])> = stress.base.iter().copied().chain(set).filter(|(k, _)| *k != "light").collect();
        let inst = Instance::with(model, &set);
        if made.iter().any(|(v, l, _)| *v == inst.values && *l == light) {
            return;
        }
        let scale = scale_of(&inst, stress.scale_keys);
        let values = inst.values.clone();
        let (target, scale) = match model.role {
            Role::Brdf => (EvalTarget::Brdf(inst), scale),
            Role::Shading => (
                EvalTarget::Material {
                    shading: Shading::Model(inst),
                    color: DVec3::splat(light),
                    ambient: DVec3::new(0.2, 0.2, 0.4) * light,
                },
                scale * light.max(f64::MIN_POSITIVE),
            ),
        };
        made.push((values, light, Case { model: stress.id, label, target, scale }));
    };
    for (label, set) in stress.cases {
        push(label.to_string(), set.to_vec());
    }
    for (label, key, x) in edge_overrides(model) {
        push(label, vec![(key, &x[..])]);
    }
    made.into_iter().map(|(_, _, c)| c).collect()
}

/// A parameter whose accepted interval the edge cases probe: a number or colour with finite
/// bounds that are errors to leave (a BRDF Explorer slider's soft range is not).
pub fn edged(p: &Param) -> bool {
    matches!(p.kind, Kind::Range | Kind::Shape | Kind::Color) && !p.soft && p.min.is_finite() && p.max.is_finite()
}

/// The edge cases of a model: ("edge KEY=VALUE", key, packed values) for every `edged`
/// parameter at its min and its max, and at 0 where it also accepts exactly 0; a colour with
/// all three components at the end.
pub fn edge_overrides(model: &Model) -> Vec<(String, &'static str, Vec<f64>)> {
    let mut v = Vec::new();
    for p in model.params.iter().filter(|p| edged(p)) {
        let zero = if p.zero && p.min > 0.0 { Some(0.0) } else { None };
        for x in zero.into_iter().chain([p.min, p.max]) {
            v.push((format!("edge {}={}", p.key, short(x)), p.key, vec![x; p.kind.width()]));
        }
    }
    v
}

/// The largest magnitude among the values of `keys` (1 without keys).
fn scale_of(i: &Instance, keys: &[&str]) -> f64 {
    if keys.is_empty() {
        return 1.0;
    }
    keys.iter()
        .filter_map(|k| i.model.offset(k))
        .flat_map(|(at, p)| i.values[at..at + p.kind.width()].iter().map(|x| x.abs()))
        .fold(0.0, f64::max)
}
