//! OpenEXR files through the `exr` crate: scanline blocks with ZIP compression (what FLIP,
//! oiiotool and Nuke read everywhere), float or half per channel as fits, named channels
//! (R G B A; P.X P.Y P.Z N.X N.Y N.Z Z materialId for the G-buffer) and header attributes.
use crate::error::{Error, Result};
use exr::prelude::*;
use std::path::Path;

/// One channel of a whole frame, row-major from the top.
pub struct Chan {
    pub name: String,
    pub samples: FlatSamples,
}

/// Header attributes of a file (names as OpenEXR spells them).
#[derive(Default)]
pub struct Attributes {
    pub world_to_camera: Option<[f32; 16]>,
    pub world_to_ndc: Option<[f32; 16]>,
    /// Typed v2f attributes (focalPx, principalPx).
    pub v2f: Vec<(&'static str, [f32; 2])>,
    /// Other named text attributes (convention, precision, device, ...).
    pub text: Vec<(&'static str, String)>,
}

/// `channels` (each width x height samples) as one EXR into `batch`.
pub fn write_in(
    batch: &mut crate::base::fsutil::Batch,
    path: &Path,
    width: u32,
    height: u32,
    channels: Vec<Chan>,
    attrs: Attributes,
) -> Result<()> {
    crate::imageio::format::output_format(path, image::ImageFormat::OpenExr)?;
    let size = (width as usize, height as usize);
    let list: Vec<AnyChannel<FlatSamples>> = channels.into_iter().map(|c| AnyChannel::new(c.name.as_str(), c.samples)).collect();
    let mut la = LayerAttributes {
        software_name: Some(Text::from(concat!("shadelab ", env!("CARGO_PKG_VERSION")))),
        world_to_camera: attrs.world_to_camera,
        world_to_normalized_device: attrs.world_to_ndc,
        ..Default::default()
    };
    for (k, [x, y]) in attrs.v2f {
        la.other.insert(Text::from(k), AttributeValue::FloatVec2(Vec2(x, y)));
    }
    for (k, v) in attrs.text {
        la.other.insert(Text::from(k), AttributeValue::Text(Text::from(v.as_str())));
    }
    let layer = Layer::new(size, la, Encoding::SMALL_LOSSLESS, AnyChannels::sort(list.into_iter().collect()));
    let image = Image::from_layer(layer);
    let mut failure = None;
    batch
        .write(path, |f| {
            image.write().to_buffered(std::io::BufWriter::with_capacity(1 << 20, f)).map_err(|e| {
                failure = Some(e.to_string());
                std::io::Error::other(e.to_string())
            })
        })
        .map_err(|e| match failure {
            Some(message) => Error::Image { path: path.to_path_buf(), message },
            None => Error::io(path, e),
        })
}

/// `write_in` on its own: the file alone, put in place.
pub fn write(path: &Path, width: u32, height: u32, channels: Vec<Chan>, attrs: Attributes) -> Result<()> {
    let mut batch = crate::base::fsutil::Batch::new();
    write_in(&mut batch, path, width, height, channels, attrs)?;
    batch.commit().map_err(|e| Error::io(path, e))
}

/// Interleaved f32 pixels of `n` channels as separate F32 channels named `names` (an
/// out-of-memory error where a plane cannot be had).
pub fn planar(names: &[&str], interleaved: &[f32]) -> Result<Vec<Chan>> {
    let n = names.len();
    let plane = |c: usize, name: &str| -> Result<Chan> {
        let mut v = Vec::new();
        let len = interleaved.len() / n;
        v.try_reserve_exact(len).map_err(|_| crate::base::alloc::out_of_memory(&format!("the EXR channel {name}"), len * 4))?;
        v.extend(interleaved.iter().skip(c).step_by(n).copied());
        Ok(Chan { name: name.to_string(), samples: FlatSamples::F32(v) })
    };
    names.iter().enumerate().map(|(c, name)| plane(c, name)).collect()
}

/// The camera's view matrix (column vectors, f64): camera looking down -z, x right, y up
/// (the exact convention's camera frame).
fn view(c: &crate::scene::Camera) -> glam::DMat4 {
    glam::DMat4::look_at_rh(c.eye, c.target, c.up)
}

/// A column-vector matrix in Imath's row-vector storage (p' = p M): the transpose, which is
/// the column-major array read row by row.
fn imath(m: glam::DMat4) -> [f32; 16] {
    m.to_cols_array().map(|v| v as f32)
}

/// worldToCamera in OpenEXR's (Imath's) row-vector convention: p_camera = p_world M.
pub fn world_to_camera(c: &crate::scene::Camera) -> [f32; 16] {
    imath(view(c))
}

/// worldToNDC for the exact convention's pinhole on a `width` x `height` image, Imath's
/// storage: after the divide by w (the depth -z_c), x and y run from -1 at the left and bottom
/// image edges to 1 at the right and top ones, and z is 1/depth (no near or far plane).
pub fn world_to_ndc(c: &crate::scene::Camera, width: u32, height: u32) -> [f32; 16] {
    let (w, h) = (width as f64, height as f64);
    let ([fx, fy], [cx, cy]) = (c.focal, c.principal);
    // Rows: sx = cx + fx x/(-z) mapped to 2 sx/w - 1; sy = cy - fy y/(-z) to 1 - 2 sy/h.
    let p = glam::DMat4::from_cols_array_2d(&[
        [2.0 * fx / w, 0.0, 0.0, 0.0],
        [0.0, 2.0 * fy / h, 0.0, 0.0],
        [1.0 - 2.0 * cx / w, 2.0 * cy / h - 1.0, 0.0, -1.0],
        [0.0, 0.0, 1.0, 0.0],
    ]);
    imath(p * view(c))
}
