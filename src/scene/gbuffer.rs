//! The G-buffer: what the CPU rasterizer leaves for both shading paths (its EXR/PNG dumps:
//! imageio::gbuffer_files).
use std::sync::Arc;

/// Material id of a pixel that no triangle covers.
pub const NO_MATERIAL: u32 = u32::MAX;

/// One pixel. f32 storage: both the f64 CPU reference and the GPU read these same values, so
/// their comparison measures shading error alone.
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Texel {
    /// World-space position.
    pub position: [f32; 3],
    /// Camera distance along the view axis (-z_c); +inf where uncovered.
    pub depth: f32,
    /// Raw interpolated normal (not renormalized).
    pub normal: [f32; 3],
    pub material: u32,
}

impl Texel {
    pub const EMPTY: Texel = Texel { position: [0.0; 3], depth: f32::INFINITY, normal: [0.0; 3], material: NO_MATERIAL };
    pub fn covered(&self) -> bool {
        self.material != NO_MATERIAL
    }
}

/// The covered pixels of a frame: only they are stored (a 1080p teapot frame covers about a
/// fifth of its pixels, and a dense frame costs the page faults of 66 MB before any shading).
#[derive(Clone, Debug)]
pub struct GBuffer {
    pub width: u32,
    pub height: u32,
    /// Row-major pixel index (row 0 at the top) of each covered texel, ascending; shared with
    /// the radiance images shaded from this G-buffer.
    pub index: Arc<[u32]>,
    /// The covered texels, in `index` order; page-aligned so that the shading pass's input
    /// buffer can be this memory itself.
    pub texels: crate::base::alloc::PageVec<Texel>,
}

impl GBuffer {
    /// From a dense row-major frame (uncovered texels are dropped).
    pub fn from_dense(width: u32, height: u32, dense: &[Texel]) -> GBuffer {
        assert_eq!(dense.len(), width as usize * height as usize, "a dense frame has width x height texels");
        let (index, texels): (Vec<u32>, Vec<Texel>) =
            dense.iter().enumerate().filter(|(_, t)| t.covered()).map(|(i, t)| (i as u32, *t)).unzip();
        GBuffer { width, height, index: index.into(), texels: crate::base::alloc::PageVec::from_slice(&texels) }
    }

    /// The whole frame, uncovered pixels as `Texel::EMPTY` (dumps, tests).
    pub fn dense(&self) -> Vec<Texel> {
        let mut d = vec![Texel::EMPTY; self.pixel_count()];
        for (&i, t) in self.index.iter().zip(&self.texels) {
            d[i as usize] = *t;
        }
        d
    }

    /// The texel at row-major pixel `i` (`Texel::EMPTY` where uncovered).
    pub fn texel_at(&self, i: usize) -> Texel {
        match self.index.binary_search(&(i as u32)) {
            Ok(k) => self.texels[k],
            Err(_) => Texel::EMPTY,
        }
    }

    pub fn covered_count(&self) -> usize {
        self.texels.len()
    }

    /// width x height.
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }
}
