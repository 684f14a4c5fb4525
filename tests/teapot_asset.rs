//! The committed teapot is exactly what `shadelab teapot --segments 12` generates.
mod common;
use common::*;

#[test]
fn the_committed_teapot_is_reproducible() {
    let dir = scratch_dir("teapot-asset");
    let out = dir.join("teapot.obj");
    let (code, stdout, err) = shadelab(&["teapot", "--segments", "12", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("4658 vertices, 9120 triangles"), "{stdout}");
    let fresh = std::fs::read(&out).unwrap();
    let committed = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/teapot.obj")).unwrap();
    assert!(fresh == committed, "assets/teapot.obj differs from a fresh generation");
    let mesh = shadelab::mesh::Mesh::load(&out).unwrap();
    assert_eq!(mesh.triangles.len(), 9120);
}
