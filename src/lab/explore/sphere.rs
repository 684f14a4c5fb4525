//! The lit sphere: a unit sphere under one distant light, shaded by the real shading pass (the
//! device's f32 result, as `render` would compute it). Its G-buffer is the sphere itself,
//! intersected per pixel centre in f64, so the normals are exact rather than a tessellation's.
use crate::models::{Brdf, Convention, Material, Shading};
use crate::scene::gbuffer::{GBuffer, Texel};
use crate::scene::{Camera, Light, Object, Scene, Transform};
use glam::DVec3;

/// The camera distance and the light's (in sphere radii): far enough that the light's
/// direction varies by 1e-4 rad across the sphere, a directional light for the eye.
const EYE: f64 = 4.0;
const LIGHT: f64 = 1e4;

/// The scene: camera on +z looking at the sphere, light from `to_light` (normalized here),
/// white, one material of `brdf` alone.
pub fn scene(brdf: &Brdf, to_light: DVec3, size: u32) -> Scene {
    // The sphere's silhouette (angular radius asin(1/EYE)) fills 90 % of the image.
    let half = (1.0 / EYE).asin().tan();
    let f = 0.45 * size as f64 / half;
    Scene {
        path: "explore sphere".into(),
        convention: Convention::Exact,
        width: size,
        height: size,
        camera: Camera {
            eye: DVec3::new(0.0, 0.0, EYE),
            target: DVec3::ZERO,
            up: DVec3::Y,
            focal: [f, f],
            principal: [size as f64 / 2.0; 2],
        },
        lights: vec![Light { position: to_light.normalize() * LIGHT, color: DVec3::ONE, ambient: DVec3::ZERO }],
        // The shader generator compiles the materials objects use: one object names the
        // sphere's (its mesh is never loaded: the G-buffer below is the sphere).
        objects: vec![Object {
            mesh: "(analytic unit sphere)".into(),
            mesh_origin: "explore".into(),
            material: 0,
            transform: Transform::IDENTITY,
        }],
        materials: vec![Material { name: "sphere".into(), shading: Shading::Brdf { brdfs: vec![brdf.clone()] } }],
    }
}

/// The sphere's G-buffer for `scene`'s camera: each pixel centre's ray meets the unit sphere
/// at P, the normal is P, the depth the distance along the view axis.
pub fn gbuffer(scene: &Scene) -> GBuffer {
    let (w, h) = (scene.width, scene.height);
    let c = &scene.camera;
    let mut dense = vec![Texel::EMPTY; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            // The exact convention's pinhole: camera axes are the world's (eye on +z, up +y).
            let d = DVec3::new((x as f64 + 0.5 - c.principal[0]) / c.focal[0], -(y as f64 + 0.5 - c.principal[1]) / c.focal[1], -1.0);
            let (b, cc) = (c.eye.dot(d), c.eye.length_squared() - 1.0);
            let disc = b * b - d.length_squared() * cc;
            if disc < 0.0 {
                continue;
            }
            let t = (-b - disc.sqrt()) / d.length_squared();
            let p = c.eye + d * t;
            let n = p.normalize();
            dense[(y * w + x) as usize] =
                Texel { position: p.as_vec3().to_array(), depth: t as f32, normal: n.as_vec3().to_array(), material: 0 };
        }
    }
    GBuffer::from_dense(w, h, &dense)
}

/// The background of the lit sphere's picture: a neutral grey (sRGB 110, about 0.16 linear),
/// against which the shadow side's near-black still shows its edge, as the lit side's white does.
pub const BACKGROUND: [u8; 3] = [110, 110, 110];

/// The sphere's 8-bit picture: the shaded pixels as `q` encodes them, the rest BACKGROUND.
pub fn image(radiance: &crate::imageio::radiance::Radiance, q: crate::imageio::radiance::Quantize) -> crate::Result<image::RgbImage> {
    let mut img = radiance.to_rgb8(q)?;
    let mut covered = vec![false; img.pixels().len()];
    for &i in radiance.index.iter() {
        covered[i as usize] = true;
    }
    for (px, c) in img.pixels_mut().zip(covered) {
        if !c {
            px.0 = BACKGROUND;
        }
    }
    Ok(img)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_background_is_grey_and_an_unlit_pixel_stays_black() {
        let q = crate::imageio::radiance::png_encoding(Convention::Exact, false, false).unwrap().0;
        // 3x1: a black shaded pixel, the background, a white shaded pixel.
        let r = crate::imageio::radiance::Radiance { width: 3, height: 1, index: vec![0, 2].into(), values: vec![DVec3::ZERO, DVec3::ONE] };
        let img = image(&r, q).unwrap();
        assert_eq!([img.get_pixel(0, 0).0, img.get_pixel(1, 0).0, img.get_pixel(2, 0).0], [[0; 3], BACKGROUND, [255; 3]]);
    }

    #[test]
    fn the_sphere_fills_its_disc_with_unit_normals() {
        let b = Brdf::with(crate::models::find(crate::models::Role::Brdf, "lambert").unwrap(), &[]);
        let s = scene(&b, DVec3::Z, 101);
        let g = gbuffer(&s);
        // 90 % of the width: a disc of radius 45.45 px.
        let expect = std::f64::consts::PI * (0.45f64 * 101.0).powi(2);
        assert!((g.covered_count() as f64 / expect - 1.0).abs() < 0.05, "{} of {expect}", g.covered_count());
        for t in &g.texels {
            let p = glam::Vec3::from_array(t.position);
            assert!((p.length() - 1.0).abs() < 1e-5 && p.z > 0.0);
            assert!((t.depth as f64 - (EYE - p.z as f64)).abs() < 1e-4);
        }
        // The centre pixel looks straight at the pole.
        let centre = g.index.iter().position(|&i| i == 50 * 101 + 50).unwrap();
        assert!(g.texels[centre].normal[2] > 0.9999);
    }
}
