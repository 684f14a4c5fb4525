//! The f64 CPU reference: every covered pixel of a G-buffer shaded with the formulas of
//! `models`, in parallel over pixels.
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

/// The first model the scene's objects use that has no f64 CPU twin (a BRDF Explorer file):
/// such a scene's reference is the device's f64 render.
pub fn missing_twin(scene: &Scene) -> Option<&'static Model> {
    scene.objects.iter().flat_map(|o| scene.materials[o.material].shading.instances()).map(|i| i.model).find(|m| !m.has_cpu_twin())
}
