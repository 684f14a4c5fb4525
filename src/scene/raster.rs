//! CPU rasterizer: scene meshes -> G-buffer, in the two conventions (seed and exact) of
//! docs/scene-format.md, "Conventions".
//!
//! Rows are split into bands rasterized in parallel; every band walks all triangles in file
//! order, so the strict depth test resolves ties exactly as a serial pass would.
use crate::scene::gbuffer::{GBuffer, Texel};
use crate::scene::mesh::Mesh;
use crate::scene::{Camera, Convention, Scene};
use glam::DVec3;
use rayon::prelude::*;

/// Near plane of the exact convention, in view-axis distance: triangles are clipped there.
pub const EXACT_NEAR: f64 = 1e-4;

/// The camera frame (docs/scene-format.md, "Conventions"): f forward, r right, u up.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub eye: DVec3,
    pub f: DVec3,
    pub r: DVec3,
    pub u: DVec3,
}

impl Frame {
    pub fn new(c: &Camera) -> Frame {
        let f = (c.target - c.eye).normalize();
        let r = f.cross(c.up).normalize();
        let u = r.cross(f);
        Frame { eye: c.eye, f, r, u }
    }
    /// (x_c, y_c, z_c), z_c < 0 in front of the camera.
    pub fn to_camera(&self, p: DVec3) -> DVec3 {
        let d = p - self.eye;
        DVec3::new(self.r.dot(d), self.u.dot(d), -self.f.dot(d))
    }
}

/// A triangle vertex ready for the scan: screen position, depth and the attributes.
#[derive(Clone, Copy, Debug)]
struct Vertex {
    sx: f64,
    sy: f64,
    depth: f64,
    position: DVec3,
    normal: DVec3,
}

#[derive(Clone, Copy, Debug)]
struct Tri {
    /// Exact convention: ordered so that the interior is on the positive side of every edge
    /// function (both windings are drawn).
    v: [Vertex; 3],
    material: u32,
    /// Seed: the barycentric determinant; exact: the (positive) doubled screen area.
    area: f64,
    /// Exact: which edges own the pixels exactly on them (fill rule), and 1 / depth per vertex.
    own: [bool; 3],
    inv: [f64; 3],
    /// Pixel bounding box, inclusive, already clipped to the image.
    x0: i64,
    x1: i64,
    y0: i64,
    y1: i64,
}

/// No triangle in a pixel of the visibility buffer (which holds triangle index + 1).
const NO_TRI: u32 = 0;

/// Rasterizes all objects of `scene`; `meshes[i]` belongs to `scene.objects[i]`.
///
/// Two passes over bands of rows, each band in parallel. The visibility pass walks the band's
/// triangles in file order and keeps, per pixel, the nearest depth (f64, in scratch) and the
/// index of its triangle (in a frame-wide id buffer); within each row it tests only a
/// conservative span around the triangle (`row_span`), not the whole bounding box. The resolve
/// pass then evaluates each winner's barycentrics once, with the very expressions of the depth
/// test, straight into the band's part of the output (sized by the counts of the first pass).
/// The result is bit for bit the texel a write-on-every-depth-pass rasterizer leaves, without
/// interpolating the attributes of hidden surfaces; the only fresh memory is the id frame and
/// the output, which is what a fresh process pays page faults for (profile.md).
pub fn rasterize(scene: &Scene, meshes: &[Mesh]) -> GBuffer {
    try_rasterize(scene, meshes).unwrap_or_else(|e| panic!("{e}"))
}

/// `rasterize`, with a failed large allocation as an error (the CLI's path).
pub fn try_rasterize(scene: &Scene, meshes: &[Mesh]) -> crate::Result<GBuffer> {
    let tris = setup(scene, meshes);
    let (w, h) = (scene.width as usize, scene.height as usize);
    // Bands of a few rows: enough of them to balance the two cores, few enough that the
    // per-band walk over the triangle list stays cheap.
    let band = h.div_ceil(64).max(1);
    let convention = scene.convention;
    // Triangles binned by band, in file order: a band walks only its own (the whole list of
    // set-up triangles is megabytes, streamed once per band it would dominate the pass).
    let n_bands = h.div_ceil(band);
    let mut binned: Vec<Vec<u32>> = vec![Vec::new(); n_bands];
    for (id, t) in tris.iter().enumerate() {
        for b in binned.iter_mut().take(t.y1 as usize / band + 1).skip(t.y0 as usize / band) {
            b.push(id as u32);
        }
    }
    // Pass 1, per band: the visibility buffer (winner id + 1 per pixel, 0 = background, so
    // that the frame is a lazily zeroed allocation) and the band's covered count.
    let mut ids: Vec<u32> = crate::base::alloc::zeroed_or_error(w * h, &format!("the {w}x{h} visibility buffer"))?;
    let counts: Vec<usize> = ids
        .par_chunks_mut(band * w)
        .enumerate()
        .map_init(
            // The depth scratch is reused across the bands a thread takes: fresh buffers per
            // band would be page-faulted in anew every time.
            Vec::new,
            |zbuf: &mut Vec<f64>, (b, ids)| {
                zbuf.clear();
                zbuf.resize(ids.len(), f64::INFINITY);
                let y_start = (b * band) as i64;
                let y_end = y_start + (ids.len() / w) as i64 - 1;
                visibility(&tris, &binned[b], convention, y_start, y_end, w as i64, zbuf, ids);
                ids.iter().filter(|&&id| id != NO_TRI).count()
            },
        )
        .collect();
    // Pass 2: each band resolves its winners straight into its part of the output, in
    // parallel (both cores take the first-touch page faults of the output).
    let covered: usize = counts.iter().sum();
    // The index (and its shared copy) and the texels, checked before either is made: the copy
    // into an Arc cannot fail softly.
    crate::base::alloc::fits(covered as u64 * (4 + 4 + std::mem::size_of::<Texel>() as u64), || {
        format!("the G-buffer of {w}x{h} ({covered} covered pixels)")
    })?;
    let mut index: Vec<u32> = crate::base::alloc::zeroed_or_error(covered, "the G-buffer index")?;
    // Every texel is written below (resolve): recycled memory needs no zeroing.
    let mut texels =
        crate::base::alloc::PageVec::<Texel>::for_overwrite_or_error(covered, &format!("the G-buffer ({covered} covered pixels)"))?;
    let mut parts = Vec::with_capacity(n_bands);
    let (mut rest_i, mut rest_t) = (&mut index[..], &mut texels[..]);
    for (b, &n) in counts.iter().enumerate() {
        let (i, ri) = rest_i.split_at_mut(n);
        let (t, rt) = rest_t.split_at_mut(n);
        parts.push((b, i, t));
        (rest_i, rest_t) = (ri, rt);
    }
    parts.into_par_iter().zip(ids.par_chunks(band * w)).for_each(|((b, index, texels), ids)| {
        resolve(&tris, convention, b * band, w, ids, index, texels);
    });
    Ok(GBuffer { width: scene.width, height: scene.height, index: index.into(), texels })
}

/// Depth test of every triangle over rows `y_start..=y_end`: the nearest depth and its
/// triangle's index per pixel (strict `<`, file order: ties keep the earlier triangle).
#[allow(clippy::too_many_arguments)]
fn visibility(tris: &[Tri], band: &[u32], convention: Convention, y_start: i64, y_end: i64, w: i64, zbuf: &mut [f64], ids: &mut [u32]) {
    for &id in band {
        let tri = &tris[id as usize];
        for y in tri.y0.max(y_start)..=tri.y1.min(y_end) {
            let row = ((y - y_start) * w) as usize;
            let Some((xa, xb)) = tri.row_span(convention, y) else { continue };
            for x in xa..=xb {
                if let Some((z, _)) = tri.sample(convention, x, y) {
                    let k = row + x as usize;
                    if z < zbuf[k] {
                        zbuf[k] = z;
                        ids[k] = id + 1;
                    }
                }
            }
        }
    }
}

/// The texels of the covered pixels of a band, from the winners of its visibility pass, into
/// `index` and `texels` (exactly the band's covered count long).
fn resolve(tris: &[Tri], convention: Convention, y_start: usize, w: usize, ids: &[u32], index: &mut [u32], texels: &mut [Texel]) {
    // Most of a frame is background: blocks of ids that are all 0 are skipped with one
    // (vectorised) OR instead of a branch per pixel.
    const BLOCK: usize = 16;
    let mut out = index.iter_mut().zip(texels.iter_mut());
    for (r, row) in ids.chunks(w).enumerate() {
        let y = (y_start + r) as i64;
        for (b, block) in row.chunks(BLOCK).enumerate() {
            if block.iter().fold(0, |a, &id| a | id) == NO_TRI {
                continue;
            }
            for (j, &id) in block.iter().enumerate().filter(|(_, &id)| id != NO_TRI) {
                let x = (b * BLOCK + j) as i64;
                let tri = &tris[id as usize - 1];
                let (z, wt) = tri.sample(convention, x, y).expect("the visibility pass found this pixel inside");
                let (i, texel) = out.next().expect("the band's covered count");
                *i = (y as usize * w + x as usize) as u32;
                *texel = tri.texel(z, wt);
            }
        }
    }
}

/// Every object's triangles, projected, set up for the scan and clipped (exact convention).
fn setup(scene: &Scene, meshes: &[Mesh]) -> Vec<Tri> {
    let frame = Frame::new(&scene.camera);
    let (w, h) = (scene.width as i64, scene.height as i64);
    let mut tris = Vec::new();
    for (obj, mesh) in scene.objects.iter().zip(meshes) {
        for t in &mesh.triangles {
            let corner = |i: u32| {
                let p = mesh.positions[i as usize];
                (p, mesh.normals[i as usize], frame.to_camera(p))
            };
            let c = t.map(corner);
            match scene.convention {
                Convention::Seed => tris.extend(setup_seed(&scene.camera, c, obj.material as u32, w, h)),
                Convention::Exact => {
                    for poly in clip_near(c) {
                        tris.extend(setup_exact(&scene.camera, poly, obj.material as u32, w, h));
                    }
                }
            }
        }
    }
    tris
}

impl Tri {
    /// Depth and interpolation weights at pixel (x, y), None where the pixel is outside.
    fn sample(&self, c: Convention, x: i64, y: i64) -> Option<(f64, [f64; 3])> {
        match c {
            Convention::Seed => sample_seed(self, x, y),
            Convention::Exact => sample_exact(self, x, y),
        }
    }

    fn texel(&self, depth: f64, [w0, w1, w2]: [f64; 3]) -> Texel {
        let [a, b, c] = &self.v;
        let p = w0 * a.position + w1 * b.position + w2 * c.position;
        let n = w0 * a.normal + w1 * b.normal + w2 * c.normal;
        Texel { position: p.as_vec3().to_array(), depth: depth as f32, normal: n.as_vec3().to_array(), material: self.material }
    }

    /// The pixels of row `y` that can be inside, clipped to the bounding box: for each edge
    /// function (linear in x along the row) its zero crossing, widened by a margin (1e-3 px
    /// plus 1e-9 of the distance to the crossing) that is orders of magnitude above the rounding
    /// error of the crossing, so that the exact inside test below decides every pixel.
    fn row_span(&self, c: Convention, y: i64) -> Option<(i64, i64)> {
        let (mut lo, mut hi) = (self.x0 as f64, self.x1 as f64);
        let x0 = self.x0 as f64;
        for (value, slope) in self.edge_lines(c, y) {
            let offset = value / slope;
            let cross = x0 - offset;
            if !cross.is_finite() {
                continue; // the edge runs along the row: no bound from it
            }
            let margin = 1e-3 + 1e-9 * offset.abs();
            if slope > 0.0 {
                lo = lo.max((cross - margin).ceil());
            } else {
                hi = hi.min((cross + margin).floor());
            }
        }
        (lo <= hi).then_some((lo as i64, hi as i64))
    }

    /// The three inside functions along row `y`: (value at x0, slope per pixel); a pixel is
    /// inside where all are >= 0 (up to the fill rule).
    fn edge_lines(&self, c: Convention, y: i64) -> [(f64, f64); 3] {
        let [a, b, cc] = &self.v;
        match c {
            Convention::Seed => {
                let (px, py) = (self.x0 as f64, y as f64);
                let det = self.area;
                let l0 = ((b.sy - cc.sy) * (px - cc.sx) + (cc.sx - b.sx) * (py - cc.sy)) / det;
                let l1 = ((cc.sy - a.sy) * (px - cc.sx) + (a.sx - cc.sx) * (py - cc.sy)) / det;
                let (s0, s1) = ((b.sy - cc.sy) / det, (cc.sy - a.sy) / det);
                [(l0, s0), (l1, s1), (1.0 - l0 - l1, -(s0 + s1))]
            }
            Convention::Exact => {
                let (px, py) = (self.x0 as f64 + 0.5, y as f64 + 0.5);
                let line = |p: &Vertex, q: &Vertex| (edge(p, q, px, py), -(q.sy - p.sy));
                [line(b, cc), line(cc, a), line(a, b)]
            }
        }
    }
}

/// The pixel bounding box of a triangle whose pixels are sampled at `offset` (0 for the
/// seed convention's integer coordinates, 0.5 for pixel centres), None when the triangle holds
/// no sample point at all: a triangle smaller than a pixel that falls between samples is
/// dropped here instead of being set up and scanned (thousands of small objects make millions
/// of them). The margin of 1e-6 px is far above the rounding of the inside tests, so no
/// triangle that could cover a sample is dropped.
fn bbox(v: &[Vertex; 3], w: i64, h: i64, offset: f64) -> Option<(i64, i64, i64, i64)> {
    let minx = v.iter().map(|v| v.sx).fold(f64::INFINITY, f64::min);
    let maxx = v.iter().map(|v| v.sx).fold(f64::NEG_INFINITY, f64::max);
    let miny = v.iter().map(|v| v.sy).fold(f64::INFINITY, f64::min);
    let maxy = v.iter().map(|v| v.sy).fold(f64::NEG_INFINITY, f64::max);
    if !(minx.is_finite() && maxx.is_finite() && miny.is_finite() && maxy.is_finite()) {
        return None;
    }
    const MARGIN: f64 = 1e-6;
    let holds_a_sample = |lo: f64, hi: f64| (lo - offset - MARGIN).ceil() <= (hi - offset + MARGIN).floor();
    if !(holds_a_sample(minx, maxx) && holds_a_sample(miny, maxy)) {
        return None;
    }
    // Clamp in f64 before the cast so that far-off vertices cannot overflow i64.
    let lim = |v: f64, hi: i64| v.clamp(-1.0, hi as f64 + 1.0) as i64;
    let x0 = lim(minx.floor() - 1.0, w).max(0);
    let x1 = lim(maxx.ceil() + 1.0, w).min(w - 1);
    let y0 = lim(miny.floor() - 1.0, h).max(0);
    let y1 = lim(maxy.ceil() + 1.0, h).min(h - 1);
    (x0 <= x1 && y0 <= y1).then_some((x0, x1, y0, y1))
}

// ---- seed: the exercise framework ----

fn setup_seed(cam: &Camera, c: [(DVec3, DVec3, DVec3); 3], material: u32, w: i64, h: i64) -> Option<Tri> {
    // The framework has no clipping; a vertex at or behind the eye would project through it.
    if c.iter().any(|(_, _, pc)| pc.z >= 0.0) {
        return None;
    }
    let v = c.map(|(p, n, pc)| Vertex {
        sx: cam.principal[0] + cam.focal[0] * pc.x / pc.z,
        sy: cam.principal[1] + cam.focal[1] * pc.y / pc.z,
        depth: -pc.z,
        position: p,
        normal: n,
    });
    let (x0, x1, y0, y1) = bbox(&v, w, h, 0.0)?;
    let [a, b, c] = v;
    let det = (b.sy - c.sy) * (a.sx - c.sx) + (c.sx - b.sx) * (a.sy - c.sy);
    (det != 0.0).then_some(Tri { v, material, area: det, own: [true; 3], inv: [0.0; 3], x0, x1, y0, y1 })
}

/// The framework's test at integer pixel coordinates: screen-space barycentrics, all >= 0.
fn sample_seed(t: &Tri, x: i64, y: i64) -> Option<(f64, [f64; 3])> {
    let [a, b, c] = t.v;
    let det = t.area;
    let (px, py) = (x as f64, y as f64);
    let l0 = ((b.sy - c.sy) * (px - c.sx) + (c.sx - b.sx) * (py - c.sy)) / det;
    let l1 = ((c.sy - a.sy) * (px - c.sx) + (a.sx - c.sx) * (py - c.sy)) / det;
    let l2 = 1.0 - l0 - l1;
    if l0 < 0.0 || l1 < 0.0 || l2 < 0.0 {
        return None;
    }
    Some((l0 * a.depth + l1 * b.depth + l2 * c.depth, [l0, l1, l2]))
}

// ---- exact: pinhole, pixel centres, perspective-correct, top-left fill rule ----

/// Clips a camera-space triangle against depth >= EXACT_NEAR; returns 0, 1 or 2 triangles.
fn clip_near(c: [(DVec3, DVec3, DVec3); 3]) -> Vec<[(DVec3, DVec3, DVec3); 3]> {
    let inside = |v: &(DVec3, DVec3, DVec3)| -v.2.z >= EXACT_NEAR;
    if c.iter().all(inside) {
        return vec![c];
    }
    let mut poly = Vec::with_capacity(4);
    for i in 0..3 {
        let (p, q) = (c[i], c[(i + 1) % 3]);
        if inside(&p) {
            poly.push(p);
        }
        if inside(&p) != inside(&q) {
            let (dp, dq) = (-p.2.z, -q.2.z);
            let s = (EXACT_NEAR - dp) / (dq - dp);
            poly.push((p.0.lerp(q.0, s), p.1.lerp(q.1, s), p.2.lerp(q.2, s)));
        }
    }
    (1..poly.len().saturating_sub(1)).map(|i| [poly[0], poly[i], poly[i + 1]]).collect()
}

fn setup_exact(cam: &Camera, c: [(DVec3, DVec3, DVec3); 3], material: u32, w: i64, h: i64) -> Option<Tri> {
    let v = c.map(|(p, n, pc)| {
        let depth = -pc.z;
        Vertex {
            sx: cam.principal[0] + cam.focal[0] * pc.x / depth,
            sy: cam.principal[1] - cam.focal[1] * pc.y / depth,
            depth,
            position: p,
            normal: n,
        }
    });
    let (x0, x1, y0, y1) = bbox(&v, w, h, 0.5)?;
    let [mut a, mut b, c] = v;
    let mut area = edge(&a, &b, c.sx, c.sy);
    if area == 0.0 {
        return None;
    }
    if area < 0.0 {
        // Both windings are drawn: orient so that the interior is on the positive side.
        std::mem::swap(&mut a, &mut b);
        area = -area;
    }
    let own = [owns(&b, &c), owns(&c, &a), owns(&a, &b)];
    let inv = [1.0 / a.depth, 1.0 / b.depth, 1.0 / c.depth];
    Some(Tri { v: [a, b, c], material, area, own, inv, x0, x1, y0, y1 })
}

fn edge(a: &Vertex, b: &Vertex, px: f64, py: f64) -> f64 {
    (b.sx - a.sx) * (py - a.sy) - (b.sy - a.sy) * (px - a.sx)
}

/// Top-left rule (y down): an edge owns the pixels exactly on it when it is a top edge
/// (horizontal, interior below) or a left edge. Shared edges are then drawn exactly once.
fn owns(a: &Vertex, b: &Vertex) -> bool {
    let (dx, dy) = (b.sx - a.sx, b.sy - a.sy);
    dy < 0.0 || (dy == 0.0 && dx > 0.0)
}

/// Pixel centres, the top-left fill rule, perspective-correct weights.
fn sample_exact(t: &Tri, x: i64, y: i64) -> Option<(f64, [f64; 3])> {
    let [a, b, c] = &t.v;
    let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
    let e = [edge(b, c, px, py), edge(c, a, px, py), edge(a, b, px, py)];
    if (0..3).any(|i| e[i] < 0.0 || (e[i] == 0.0 && !t.own[i])) {
        return None;
    }
    // Screen barycentrics, then perspective-correct weights (divide by depth).
    let (area, inv) = (t.area, t.inv);
    let wgt = [e[0] / area * inv[0], e[1] / area * inv[1], e[2] / area * inv[2]];
    let sum = wgt[0] + wgt[1] + wgt[2];
    let z = 1.0 / sum;
    Some((z, [wgt[0] * z, wgt[1] * z, wgt[2] * z]))
}
