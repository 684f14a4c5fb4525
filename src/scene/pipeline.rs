//! Scene file -> meshes -> G-buffer: the part both shading paths share.
use crate::error::{Error, Result};
use crate::scene::gbuffer::GBuffer;
use crate::scene::mesh::Mesh;
use crate::scene::raster::try_rasterize;
use crate::scene::Scene;
use std::path::Path;
use std::time::Instant;

pub struct Prepared {
    pub scene: Scene,
    pub gbuffer: GBuffer,
    /// Scene file and meshes read, in ms.
    pub load_ms: f64,
    /// The rasterizer, in ms.
    pub raster_ms: f64,
}

/// Loads every mesh of the scene once (objects sharing a file share the load) and places it
/// in world space with the object's transform.
pub fn load_meshes(scene: &Scene) -> Result<Vec<Mesh>> {
    // Parses of larger OBJ files are kept in the cache directory.
    let cache = crate::base::cache::default_dir();
    let mut loaded: Vec<(&Path, Mesh)> = Vec::new();
    for o in &scene.objects {
        if !loaded.iter().any(|(p, _)| *p == o.mesh.as_path()) {
            let mesh = Mesh::load_kept(&o.mesh, cache.as_deref()).map_err(|e| match e {
                Error::Mesh { file, message } => Error::Mesh { file, message: format!("{message} (named at {})", o.mesh_origin) },
                other => other,
            })?;
            loaded.push((&o.mesh, mesh));
        }
    }
    scene
        .objects
        .iter()
        .map(|o| {
            let mut m = loaded.iter().find(|(p, _)| *p == o.mesh.as_path()).map(|(_, m)| m.clone()).expect("loaded above");
            let t = o.transform;
            if !t.is_identity() {
                m.positions.iter_mut().for_each(|p| *p = t.point(*p));
                m.normals.iter_mut().for_each(|n| *n = t.rotate(*n));
            }
            Ok(m)
        })
        .collect()
}

pub fn prepare(path: &Path) -> Result<Prepared> {
    let t = Instant::now();
    let scene = Scene::load(path)?;
    let mut p = prepare_scene(scene)?;
    p.load_ms = t.elapsed().as_secs_f64() * 1e3 - p.raster_ms;
    Ok(p)
}

/// Per-pixel bytes a render needs at its peak whatever it covers: the rasterizer's visibility
/// ids (4 bytes; freed before the 8-bit image of 3 is made).
pub const FRAME_BYTES_PER_PIXEL: u64 = 4;

pub fn prepare_scene(scene: Scene) -> Result<Prepared> {
    crate::base::alloc::check_frame_fits(scene.width, scene.height, FRAME_BYTES_PER_PIXEL, "the frame buffers")?;
    let t = Instant::now();
    let meshes = load_meshes(&scene)?;
    let load_ms = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let gbuffer = try_rasterize(&scene, &meshes)?;
    let raster_ms = t.elapsed().as_secs_f64() * 1e3;
    Ok(Prepared { scene, gbuffer, load_ms, raster_ms })
}
