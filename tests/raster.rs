//! Rasterizer properties in both conventions, and the G-buffer dumps.
mod common;
use common::*;
use glam::DVec3;
use shadelab::scene::mesh::Mesh;
use shadelab::scene::raster::{rasterize, Frame};
use shadelab::scene::Scene;
use std::path::Path;

fn scene(convention: &str, objects: usize) -> Scene {
    let mut text = format!(
        "convention = \"{convention}\"\n[image]\nwidth = 97\nheight = 61\n[camera]\neye = [0.3, 0.8, 6.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfocal_px = [80.0, 80.0]\n[materials.m]\nshading = \"lambert\"\nalbedo = 1.0\n"
    );
    for _ in 0..objects {
        text.push_str("[[objects]]\nmesh = \"x.obj\"\nmaterial = \"m\"\n");
    }
    Scene::parse(&text, Path::new("test.toml")).unwrap()
}

fn tri(p: [DVec3; 3]) -> Mesh {
    Mesh { positions: p.to_vec(), normals: vec![DVec3::Z; 3], triangles: vec![[0, 1, 2]] }
}

/// A tilted quad split along its diagonal.
fn quad() -> [DVec3; 4] {
    [DVec3::new(-2.0, -1.5, -1.0), DVec3::new(2.1, -1.2, 0.5), DVec3::new(1.9, 1.4, 1.2), DVec3::new(-1.8, 1.1, -0.7)]
}

#[test]
fn exact_fill_rule_covers_shared_edges_exactly_once() {
    let q = quad();
    let (a, b) = (tri([q[0], q[1], q[2]]), tri([q[0], q[2], q[3]]));
    let s1 = scene("exact", 1);
    let ga = rasterize(&s1, std::slice::from_ref(&a));
    let gb = rasterize(&s1, std::slice::from_ref(&b));
    let both = rasterize(&scene("exact", 2), &[a, b]);
    let (ga, gb, both) = (ga.dense(), gb.dense(), both.dense());
    let mut shared_edge_pixels = 0;
    for i in 0..both.len() {
        let (ca, cb) = (ga[i].covered(), gb[i].covered());
        assert!(!(ca && cb), "pixel {i} covered by both triangles");
        assert_eq!(ca || cb, both[i].covered());
        shared_edge_pixels += (ca || cb) as usize;
    }
    assert!(shared_edge_pixels > 1000, "{shared_edge_pixels}");
    // Every pixel centre strictly inside the quad (away from its four outer edges) is covered
    // by one of the two triangles: none on the shared diagonal is dropped by both.
    let frame = Frame::new(&s1.camera);
    let cam = &s1.camera;
    let screen: Vec<(f64, f64)> = q
        .iter()
        .map(|&p| {
            let c = frame.to_camera(p);
            (cam.principal[0] + cam.focal[0] * c.x / -c.z, cam.principal[1] - cam.focal[1] * c.y / -c.z)
        })
        .collect();
    let side = |a: (f64, f64), b: (f64, f64), p: (f64, f64)| {
        ((b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0)) / ((b.0 - a.0).hypot(b.1 - a.1))
    };
    let orientation = side(screen[0], screen[1], screen[2]).signum();
    let mut interior = 0;
    for i in 0..both.len() {
        let p = ((i % 97) as f64 + 0.5, (i / 97) as f64 + 0.5);
        let inside = (0..4).all(|k| orientation * side(screen[k], screen[(k + 1) % 4], p) > 1e-6);
        if inside {
            interior += 1;
            assert!(ga[i].covered() || gb[i].covered(), "pixel {i} inside the quad is dropped by both triangles");
        }
    }
    assert!(interior > 1000, "{interior}");
}

#[test]
fn exact_interpolation_is_perspective_correct() {
    let q = quad();
    let s = scene("exact", 2);
    let g = rasterize(&s, &[tri([q[0], q[1], q[2]]), tri([q[0], q[2], q[3]])]);
    let frame = Frame::new(&s.camera);
    let mut n = 0;
    for (&i, t) in g.index.iter().zip(&g.texels) {
        let i = i as usize;
        // The interpolated world position must project back onto the pixel centre.
        let pc = frame.to_camera(glam::Vec3::from(t.position).as_dvec3());
        let sx = s.camera.principal[0] + s.camera.focal[0] * pc.x / -pc.z;
        let sy = s.camera.principal[1] - s.camera.focal[1] * pc.y / -pc.z;
        let (x, y) = ((i % 97) as f64 + 0.5, (i / 97) as f64 + 0.5);
        assert!((sx - x).abs() < 1e-3 && (sy - y).abs() < 1e-3, "pixel ({x},{y}) -> ({sx},{sy})");
        assert!((t.depth as f64 + pc.z).abs() < 1e-4 * t.depth as f64);
        n += 1;
    }
    assert!(n > 1000);
}

#[test]
fn seed_projection_mirrors_x_and_samples_integer_pixels() {
    // A small triangle right of the eye (+x) lands left of the image centre in "seed".
    let s = scene("seed", 1);
    let m = tri([DVec3::new(1.0, 0.0, 0.0), DVec3::new(1.6, 0.0, 0.0), DVec3::new(1.3, 0.5, 0.0)]);
    let g = rasterize(&s, std::slice::from_ref(&m));
    let xs: Vec<usize> = g.index.iter().map(|&i| i as usize % 97).collect();
    assert!(!xs.is_empty() && xs.iter().all(|&x| x < 48), "{xs:?}");
    let g = rasterize(&scene("exact", 1), &[m]);
    assert!(!g.index.is_empty() && g.index.iter().all(|&i| i % 97 > 48));
}

#[test]
fn seed_normals_are_interpolated_raw_not_renormalized() {
    let s = scene("seed", 1);
    let mut m = tri([DVec3::new(-2.0, -1.5, 0.0), DVec3::new(2.0, -1.5, 0.0), DVec3::new(0.0, 1.5, 0.0)]);
    m.normals = vec![DVec3::X, DVec3::Y, DVec3::Z];
    let g = rasterize(&s, &[m]);
    let short = g.texels.iter().filter(|t| t.covered()).filter(|t| glam::Vec3::from(t.normal).length() < 0.99).count();
    assert!(short > 100, "interior normals of orthogonal corners are shorter than 1 ({short})");
}

#[test]
fn gbuffer_dump_is_readable_exr_with_coverage_in_alpha() {
    let Some(seed) = seed_dir() else { return };
    let p = shadelab::scene::pipeline::prepare(&seed.join("scenes/lambert-renderer.toml")).unwrap();
    let dir = scratch_dir("gbuffer-dump");
    p.gbuffer.write_dir(&dir).unwrap();
    let pos = image::open(dir.join("position.exr")).unwrap().to_rgba32f();
    let nrm = image::open(dir.join("normal.exr")).unwrap().to_rgb32f();
    assert_eq!(pos.dimensions(), (500, 480));
    let mut covered = 0;
    for (i, t) in p.gbuffer.dense().iter().enumerate() {
        let (x, y) = (i as u32 % 500, i as u32 / 500);
        let a = pos.get_pixel(x, y).0;
        assert_eq!(a[3], t.covered() as u32 as f32);
        if t.covered() {
            assert_eq!([a[0], a[1], a[2]], t.position);
            assert_eq!(nrm.get_pixel(x, y).0, t.normal);
            covered += 1;
        }
    }
    assert_eq!(covered, p.gbuffer.covered_count());
    for f in ["normal.png", "depth.png", "coverage.png", "depth.exr"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
}

#[test]
fn sparse_gbuffer_lists_every_covered_pixel_once_in_row_major_order() {
    let q = quad();
    let g = rasterize(&scene("seed", 2), &[tri([q[0], q[1], q[2]]), tri([q[0], q[2], q[3]])]);
    assert!(g.index.windows(2).all(|w| w[0] < w[1]), "ascending, no duplicates");
    assert_eq!(g.index.len(), g.texels.len());
    assert!(g.texels.iter().all(|t| t.covered()));
    let dense = g.dense();
    assert_eq!(dense.iter().filter(|t| t.covered()).count(), g.covered_count());
    for (&i, t) in g.index.iter().zip(&g.texels) {
        assert_eq!(dense[i as usize], *t);
        assert_eq!(g.texel_at(i as usize), *t);
    }
    assert!(!g.texel_at(0).covered(), "the corner pixel is background");
}

#[test]
fn sub_pixel_triangles_cover_exactly_the_samples_they_hold() {
    // Triangles a tenth of a pixel across, placed in screen space: around a sample point they
    // cover exactly that pixel, between samples nothing (the early cull of triangles that hold
    // no sample must not drop one that does).
    for conv in ["seed", "exact"] {
        let s = scene(conv, 1);
        let f = Frame::new(&s.camera);
        let d = (s.camera.target - s.camera.eye).length();
        let (fx, fy, cx, cy) = (s.camera.focal[0], s.camera.focal[1], s.camera.principal[0], s.camera.principal[1]);
        // The world point on the plane through the target that projects to (sx, sy).
        let world = |sx: f64, sy: f64| {
            let (xc, yc) =
                if conv == "seed" { ((sx - cx) * -d / fx, (sy - cy) * -d / fy) } else { ((sx - cx) * d / fx, -(sy - cy) * d / fy) };
            f.eye + f.r * xc + f.u * yc + f.f * d
        };
        let sample = if conv == "seed" { (40.0, 25.0) } else { (40.5, 25.5) };
        for (shift, expect) in [(0.0, 1), (0.5, 0)] {
            let (sx, sy) = (sample.0 + shift, sample.1 + shift);
            let t = [world(sx - 0.05, sy - 0.04), world(sx + 0.05, sy - 0.04), world(sx, sy + 0.06)];
            let g = rasterize(&s, &[tri(t)]);
            assert_eq!(g.covered_count(), expect, "{conv}: probe at ({sx}, {sy})");
        }
    }
}

/// A 64x48 view in which a world point (x, y, 0) lands exactly (no rounding) on screen at
/// (32 + x, 24 - y) in "exact" and at (32 - x, 24 - y) in "seed" (focal 4 at distance 4).
fn screen_scene(convention: &str) -> Scene {
    let text = format!(
        "convention = \"{convention}\"\n[image]\nwidth = 64\nheight = 48\n[camera]\neye = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfocal_px = [4.0, 4.0]\n[[objects]]\nmesh = \"x.obj\"\nmaterial = \"m\"\n[materials.m]\nshading = \"lambert\"\nalbedo = 1.0\n"
    );
    Scene::parse(&text, Path::new("test.toml")).unwrap()
}

/// The triangle whose vertices land on the given screen points of `screen_scene(convention)`.
fn screen_tri(convention: &str, p: [(f64, f64); 3]) -> Mesh {
    let sign = if convention == "seed" { -1.0 } else { 1.0 };
    tri(p.map(|(sx, sy)| DVec3::new(sign * (sx - 32.0), 24.0 - sy, 0.0)))
}

/// Eight triangles around (cx, cy), each with legs of 16 px along the axes and diagonals, so
/// that its spokes and outer edges run through sample points and every screen-space
/// determinant is +-256 (barycentrics on a sample are then exact binary fractions).
fn fan(cx: f64, cy: f64) -> Vec<[(f64, f64); 3]> {
    let ring = [(1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (-1.0, 1.0), (-1.0, 0.0), (-1.0, -1.0), (0.0, -1.0), (1.0, -1.0)];
    let at = |(dx, dy): (f64, f64)| (cx + 16.0 * dx, cy + 16.0 * dy);
    (0..8).map(|k| [(cx, cy), at(ring[k]), at(ring[(k + 1) % 8])]).collect()
}

/// Twice the signed area of (a, b, p): exact for these small integer and half-integer points.
fn cross(a: (f64, f64), b: (f64, f64), p: (f64, f64)) -> f64 {
    (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0)
}

/// Exact convention: every pixel centre strictly inside the fan's square, including the
/// shared centre vertex and the centres lying exactly on the eight shared spokes, is covered
/// by exactly one triangle (the top-left rule); none is dropped by all.
#[test]
fn exact_shared_edges_and_vertices_through_pixel_centres_are_covered_exactly_once() {
    let s = screen_scene("exact");
    let tris = fan(32.5, 24.5);
    let covers: Vec<Vec<bool>> =
        tris.iter().map(|t| rasterize(&s, &[screen_tri("exact", *t)]).dense().iter().map(|x| x.covered()).collect()).collect();
    let (mut inside, mut on_spoke) = (0, 0);
    for i in 0..64 * 48 {
        let p = ((i % 64) as f64 + 0.5, (i / 64) as f64 + 0.5);
        if (p.0 - 32.5).abs() >= 16.0 || (p.1 - 24.5).abs() >= 16.0 {
            continue;
        }
        inside += 1;
        on_spoke += tris.iter().any(|t| cross(t[0], t[1], p) == 0.0 || cross(t[0], t[2], p) == 0.0) as usize;
        let n = covers.iter().filter(|c| c[i]).count();
        assert_eq!(n, 1, "pixel centre {p:?} covered by {n} triangles");
    }
    // 31x31 centres inside, 8 spokes of 15 centres plus the centre itself on the spokes.
    assert_eq!((inside, on_spoke), (31 * 31, 8 * 15 + 1));
}

/// Seed convention (docs/scene-format.md): a pixel is inside when all three barycentrics are at
/// least 0, so each triangle covers exactly the integer sample points of its closed area:
/// those on its edges and vertices included, shared ones covered by every triangle holding them.
#[test]
fn seed_covers_the_closed_triangle_edges_and_vertices_included() {
    let s = screen_scene("seed");
    let mut on_boundary = 0;
    for t in fan(32.0, 24.0) {
        let got = rasterize(&s, &[screen_tri("seed", t)]).dense();
        let area = cross(t[0], t[1], t[2]);
        assert_eq!(area.abs(), 256.0);
        for (i, texel) in got.iter().enumerate() {
            let p = ((i % 64) as f64, (i / 64) as f64);
            let e = [cross(t[1], t[2], p), cross(t[2], t[0], p), cross(t[0], t[1], p)].map(|e| e * area.signum());
            let closed = e.iter().all(|&e| e >= 0.0);
            on_boundary += (closed && e.contains(&0.0)) as usize;
            assert_eq!(texel.covered(), closed, "triangle {t:?}, sample {p:?}, edge functions {e:?}");
        }
    }
    // Each triangle has 16 + 16 + 16 samples on its boundary (three vertices, legs of 16).
    assert_eq!(on_boundary, 8 * 48);
}
