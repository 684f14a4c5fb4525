//! The facts of a render, written into its EXR header and PNG text chunks as pbrt-v4 writes
//! its own: the camera (worldToCamera, worldToNDC, focal length and principal point as typed
//! v2f), the precision, the device and driver, the models, the scene file's name and SHA-256,
//! the render time.
use crate::scene::{Convention, Scene};
use sha2::Digest;

/// What the scene does not say: how it was rendered.
pub struct Facts {
    pub precision: String,
    pub device: String,
    pub driver: String,
    pub models: Vec<String>,
    /// From the scene's load to the write, in ms.
    pub render_ms: f64,
}

/// The facts as (OpenEXR-style name, text) pairs, the PNG's tEXt chunks and the EXR's text
/// attributes alike.
pub fn text(scene: &Scene, f: &Facts) -> Vec<(&'static str, String)> {
    let name = scene.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    // The scene was read moments ago; a file changed or gone since is said, not an error.
    let hash = match crate::base::fsutil::read_input(&scene.path, 64 << 20) {
        Ok(bytes) => format!("sha256:{:x}", sha2::Sha256::digest(&bytes)),
        Err(e) => format!("unavailable ({e})"),
    };
    let c = &scene.camera;
    let convention = if scene.convention == Convention::Seed { "seed" } else { "exact" };
    vec![
        ("Software", concat!("shadelab ", env!("CARGO_PKG_VERSION")).to_string()),
        ("sceneFile", name),
        ("sceneHash", hash),
        ("convention", convention.to_string()),
        ("precision", f.precision.clone()),
        ("device", f.device.clone()),
        ("driver", f.driver.clone()),
        ("models", f.models.join(" ")),
        ("materials", scene.materials.iter().enumerate().map(|(i, m)| format!("{i}={}", m.name)).collect::<Vec<_>>().join(" ")),
        ("renderTimeMs", format!("{:.1}", f.render_ms)),
        ("focalPx", format!("{} {}", c.focal[0], c.focal[1])),
        ("principalPx", format!("{} {}", c.principal[0], c.principal[1])),
        ("eye", format!("{} {} {}", c.eye.x, c.eye.y, c.eye.z)),
    ]
}

/// The EXR header of a render: the camera matrices and typed v2f camera values, the rest as
/// text (OpenEXR's `software` is written by exrfile itself).
pub fn exr_attributes(scene: &Scene, width: u32, height: u32, f: &Facts) -> crate::imageio::exr::Attributes {
    let c = &scene.camera;
    let typed = ["Software", "focalPx", "principalPx"];
    crate::imageio::exr::Attributes {
        world_to_camera: Some(crate::imageio::exr::world_to_camera(c)),
        // The seed's projection is no pinhole in OpenEXR's terms: no worldToNDC for it.
        world_to_ndc: (scene.convention == Convention::Exact).then(|| crate::imageio::exr::world_to_ndc(c, width, height)),
        v2f: vec![("focalPx", c.focal.map(|v| v as f32)), ("principalPx", c.principal.map(|v| v as f32))],
        text: text(scene, f).into_iter().filter(|(k, _)| !typed.contains(k)).collect(),
    }
}
