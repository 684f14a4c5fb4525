//! The committed teapot is exactly what `shadelab-teapot --segments 12` generates.
mod common;
use common::*;

#[test]
fn the_committed_teapot_is_reproducible() {
    let dir = scratch_dir("teapot-asset");
    let out = dir.join("teapot.obj");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab-teapot"))
        .args(["--segments", "12", "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    let (code, stdout, err) = (
        run.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&run.stdout).into_owned(),
        String::from_utf8_lossy(&run.stderr).into_owned(),
    );
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("4658 vertices, 9120 triangles"), "{stdout}");
    let fresh = std::fs::read(&out).unwrap();
    let committed = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/teapot.obj")).unwrap();
    assert!(fresh == committed, "assets/teapot.obj differs from a fresh generation");
    let mesh = shadelab::scene::mesh::Mesh::load(&out).unwrap();
    assert_eq!(mesh.triangles.len(), 9120);
}

#[test]
fn the_segment_count_is_bounded() {
    for bad in ["0", "257", "4294967295"] {
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab-teapot"))
            .args(["--segments", bad, "-o", "/nonexistent/t.obj"])
            .output()
            .unwrap();
        assert_eq!(run.status.code(), Some(2), "{bad}");
        assert!(String::from_utf8_lossy(&run.stderr).contains("is not in 1..=256"), "{bad}");
    }
}
