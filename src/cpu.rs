//! The f64 CPU reference: every covered pixel of a G-buffer shaded with the formulas of
//! `models`, in parallel over pixels.
use crate::base::precision::Precision;
use crate::imageio::radiance::Radiance;
use crate::models::Model;
use crate::models::{shade_light, Convention, Lit, Shading, Surface};
use crate::scene::gbuffer::GBuffer;
use crate::scene::{Light, Scene};
use glam::DVec3;
use glam::Vec3;
use rayon::prelude::*;

pub fn render(scene: &Scene, gb: &GBuffer) -> Radiance {
    let eye = scene.camera.eye;
    let values = gb
        .texels
        .par_iter()
        .with_min_len(1024)
        .map(|t| {
            let s = Surface { position: Vec3::from(t.position).as_dvec3(), raw_normal: Vec3::from(t.normal).as_dvec3() };
            let material = &scene.materials[t.material as usize];
            shade(&material.shading, &scene.lights, scene.convention, eye, &s)
        })
        .collect();
    Radiance { width: gb.width, height: gb.height, index: gb.index.clone(), values }
}

/// Outgoing radiance of one surface point, summed over all lights.
pub fn shade(shading: &Shading, lights: &[Light], convention: Convention, eye: DVec3, s: &Surface) -> DVec3 {
    let view = s.view(convention, eye);
    lights.iter().map(|light| shade_light(shading, &Lit { color: light.color, ambient: light.ambient }, &view.light(light.position))).sum()
}

/// What a result is held to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reference {
    /// The f64 CPU twin of every model involved (`render`, `Brdf::eval`).
    Cpu,
    /// The device's own evaluation at this precision: a model has no CPU twin (a BRDF
    /// Explorer file).
    Device(Precision),
}

impl Reference {
    /// Its name in tables, JSON and reports.
    pub fn name(self) -> &'static str {
        match self {
            Reference::Cpu => "cpu-f64",
            Reference::Device(Precision::F64) => "gpu-f64",
            Reference::Device(Precision::F32) => "gpu-f32",
            Reference::Device(Precision::F16) => "gpu-f16",
        }
    }
}

/// The one rule for the reference of results of `models`: the f64 CPU twin where every model
/// has one; else the device's f64, or its f32 where `device_f64` says it has no f64.
pub fn reference_for<'a>(models: impl IntoIterator<Item = &'a Model>, device_f64: bool) -> Reference {
    if models.into_iter().all(Model::has_cpu_twin) {
        Reference::Cpu
    } else {
        Reference::Device(if device_f64 { Precision::F64 } else { Precision::F32 })
    }
}

/// The reference of a render of `scene` (`reference_for` over the models its objects use).
pub fn scene_reference(scene: &Scene, device_f64: bool) -> Reference {
    reference_for(scene_models(scene), device_f64)
}

fn scene_models(scene: &Scene) -> impl Iterator<Item = &'static Model> + '_ {
    scene.objects.iter().flat_map(|o| scene.materials[o.material].shading.instances()).map(|i| i.model)
}

/// The first model the scene's objects use that has no f64 CPU twin (a BRDF Explorer file):
/// such a scene's reference is the device's (`scene_reference`).
pub fn missing_twin(scene: &Scene) -> Option<&'static Model> {
    scene_models(scene).find(|m| !m.has_cpu_twin())
}
