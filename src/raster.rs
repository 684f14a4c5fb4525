//! CPU rasterizer: scene meshes -> G-buffer, in the two conventions of design.md.
//!
//! Rows are split into bands rasterized in parallel; every band walks all triangles in file
//! order, so the strict depth test resolves ties exactly as a serial pass would.
use crate::gbuffer::{GBuffer, Texel};
use crate::mesh::Mesh;
use crate::scene::{Camera, Convention, Scene};
use glam::DVec3;
use rayon::prelude::*;

/// Near plane of the exact convention, in view-axis distance: triangles are clipped there.
pub const EXACT_NEAR: f64 = 1e-4;

/// The camera frame of design.md: f forward, r right, u up.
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
    v: [Vertex; 3],
    material: u32,
    /// Pixel bounding box, inclusive, already clipped to the image.
    x0: i64,
    x1: i64,
    y0: i64,
    y1: i64,
}

/// Rasterizes all objects of `scene`; `meshes[i]` belongs to `scene.objects[i]`.
pub fn rasterize(scene: &Scene, meshes: &[Mesh]) -> GBuffer {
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
                Convention::Seed => {
                    if let Some(tri) = setup_seed(&scene.camera, c, obj.material as u32, w, h) {
                        tris.push(tri);
                    }
                }
                Convention::Exact => {
                    for poly in clip_near(c) {
                        if let Some(tri) = setup_exact(&scene.camera, poly, obj.material as u32, w, h) {
                            tris.push(tri);
                        }
                    }
                }
            }
        }
    }

    // Each band writes its own background below, in parallel.
    let mut gb = GBuffer::zeroed(scene.width, scene.height);
    // Bands of a few rows: enough of them to balance the two cores, few enough that the
    // per-band walk over the triangle list stays cheap.
    let band = ((h as usize).div_ceil(64)).max(1);
    let convention = scene.convention;
    gb.texels
        .par_chunks_mut(band * w as usize)
        .enumerate()
        .for_each(|(b, texels)| {
            let y_start = (b * band) as i64;
            let y_end = y_start + (texels.len() as i64 / w) - 1;
            texels.fill(Texel::EMPTY);
            // The depth test runs in f64; the G-buffer keeps an f32 copy of the winner's depth.
            let mut zbuf = vec![f64::INFINITY; texels.len()];
            for tri in &tris {
                let (ya, yb) = (tri.y0.max(y_start), tri.y1.min(y_end));
                if ya > yb {
                    continue;
                }
                match convention {
                    Convention::Seed => scan_seed(tri, ya, yb, y_start, w, texels, &mut zbuf),
                    Convention::Exact => scan_exact(tri, ya, yb, y_start, w, texels, &mut zbuf),
                }
            }
        });
    gb
}

fn bbox(v: &[Vertex; 3], w: i64, h: i64) -> Option<(i64, i64, i64, i64)> {
    let minx = v.iter().map(|v| v.sx).fold(f64::INFINITY, f64::min);
    let maxx = v.iter().map(|v| v.sx).fold(f64::NEG_INFINITY, f64::max);
    let miny = v.iter().map(|v| v.sy).fold(f64::INFINITY, f64::min);
    let maxy = v.iter().map(|v| v.sy).fold(f64::NEG_INFINITY, f64::max);
    if !(minx.is_finite() && maxx.is_finite() && miny.is_finite() && maxy.is_finite()) {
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
    let (x0, x1, y0, y1) = bbox(&v, w, h)?;
    Some(Tri { v, material, x0, x1, y0, y1 })
}

fn scan_seed(t: &Tri, ya: i64, yb: i64, y_start: i64, w: i64, texels: &mut [Texel], zbuf: &mut [f64]) {
    let [a, b, c] = t.v;
    let det = (b.sy - c.sy) * (a.sx - c.sx) + (c.sx - b.sx) * (a.sy - c.sy);
    if det == 0.0 {
        return;
    }
    for y in ya..=yb {
        let py = y as f64;
        for x in t.x0..=t.x1 {
            let px = x as f64;
            let l0 = ((b.sy - c.sy) * (px - c.sx) + (c.sx - b.sx) * (py - c.sy)) / det;
            let l1 = ((c.sy - a.sy) * (px - c.sx) + (a.sx - c.sx) * (py - c.sy)) / det;
            let l2 = 1.0 - l0 - l1;
            if l0 < 0.0 || l1 < 0.0 || l2 < 0.0 {
                continue;
            }
            let z = l0 * a.depth + l1 * b.depth + l2 * c.depth;
            let k = ((y - y_start) * w + x) as usize;
            if z < zbuf[k] {
                zbuf[k] = z;
                let texel = &mut texels[k];
                write(texel, z, l0 * a.position + l1 * b.position + l2 * c.position, l0 * a.normal + l1 * b.normal + l2 * c.normal, t.material);
            }
        }
    }
}

fn write(t: &mut Texel, depth: f64, p: DVec3, n: DVec3, material: u32) {
    *t = Texel {
        position: p.as_vec3().to_array(),
        depth: depth as f32,
        normal: n.as_vec3().to_array(),
        material,
    };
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
    (1..poly.len().saturating_sub(1))
        .map(|i| [poly[0], poly[i], poly[i + 1]])
        .collect()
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
    let (x0, x1, y0, y1) = bbox(&v, w, h)?;
    Some(Tri { v, material, x0, x1, y0, y1 })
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

fn scan_exact(t: &Tri, ya: i64, yb: i64, y_start: i64, w: i64, texels: &mut [Texel], zbuf: &mut [f64]) {
    let [mut a, mut b, c] = t.v;
    let mut area = edge(&a, &b, c.sx, c.sy);
    if area == 0.0 {
        return;
    }
    if area < 0.0 {
        // Both windings are drawn: orient so that the interior is on the positive side.
        std::mem::swap(&mut a, &mut b);
        area = -area;
    }
    let own = [owns(&b, &c), owns(&c, &a), owns(&a, &b)];
    let inv = [1.0 / a.depth, 1.0 / b.depth, 1.0 / c.depth];
    for y in ya..=yb {
        let py = y as f64 + 0.5;
        for x in t.x0..=t.x1 {
            let px = x as f64 + 0.5;
            let e = [edge(&b, &c, px, py), edge(&c, &a, px, py), edge(&a, &b, px, py)];
            if (0..3).any(|i| e[i] < 0.0 || (e[i] == 0.0 && !own[i])) {
                continue;
            }
            // Screen barycentrics, then perspective-correct weights (divide by depth).
            let wgt = [e[0] / area * inv[0], e[1] / area * inv[1], e[2] / area * inv[2]];
            let sum = wgt[0] + wgt[1] + wgt[2];
            let z = 1.0 / sum;
            let k = ((y - y_start) * w + x) as usize;
            if z < zbuf[k] {
                zbuf[k] = z;
                let texel = &mut texels[k];
                let (w0, w1, w2) = (wgt[0] * z, wgt[1] * z, wgt[2] * z);
                write(texel, z, w0 * a.position + w1 * b.position + w2 * c.position, w0 * a.normal + w1 * b.normal + w2 * c.normal, t.material);
            }
        }
    }
}
