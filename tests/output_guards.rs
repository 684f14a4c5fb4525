//! No command writes over one of its own inputs: every output is checked against every input
//! by identity (device and inode: symlinks, `..` and hard links are the same file), and a
//! refusal names both, exits non-zero before any work, and leaves the input byte for byte.
mod common;
use common::*;
use std::path::{Path, PathBuf};

/// A small scene in `dir`, its mesh (the plane) copied there as `mesh_name`, material `m` of
/// `material`.
fn scene_in(dir: &Path, mesh_name: &str, material: &str) -> PathBuf {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    std::fs::copy(assets.join("plane.obj"), dir.join(mesh_name)).unwrap();
    let text = format!(
        "convention = \"exact\"\n[image]\nwidth = 64\nheight = 48\n[camera]\neye = [0.0, 2.0, 9.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n[[lights]]\nposition = [-3.0, 4.0, 5.0]\ncolor = [1.0, 1.0, 1.0]\n[[objects]]\nmesh = \"{mesh_name}\"\nmaterial = \"m\"\n[materials.m]\n{material}"
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A BRDF Explorer file: a constant lobe.
const BRDF: &str = "analytic\n::begin parameters\nfloat k 0.0 1.0 0.5\n::end parameters\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(k); }\n::end shader\n";

const LAMBERT: &str = "shading = \"lambert\"\nalbedo = 0.8\n";

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Asserts a refusal naming `output` and `input`, and that `input` kept its bytes.
fn assert_refused((code, _, err): (i32, String, String), output: &str, input: &Path, before: &[u8], want_code: i32) {
    assert_eq!(code, want_code, "{err}");
    assert!(err.contains("is an input of this") && err.contains(output), "{err}");
    assert!(err.contains(input.file_name().unwrap().to_str().unwrap()), "names the input: {err}");
    assert_eq!(std::fs::read(input).unwrap(), before, "{} survives", input.display());
}

/// `render -o b.png` where b.png is the scene's BRDF Explorer file (and a hard link to it).
#[test]
fn render_refuses_to_write_over_the_scenes_brdf_file() {
    let dir = scratch_dir("guard-render-brdf");
    let brdf = dir.join("b.png");
    std::fs::write(&brdf, BRDF).unwrap();
    let scene = scene_in(&dir, "plane.obj", "shading = \"brdf\"\n[[materials.m.brdfs]]\nmodel = \"explorer\"\nfile = \"b.png\"\n");
    let before = std::fs::read(&brdf).unwrap();
    assert_refused(shadelab(&["render", s(&scene), "-o", s(&brdf)]), "b.png", &brdf, &before, 1);
    std::fs::hard_link(&brdf, dir.join("hard.png")).unwrap();
    assert_refused(shadelab(&["render", s(&scene), "-o", s(&dir.join("hard.png"))]), "hard.png", &brdf, &before, 1);
}

/// `gbuffer -o .` in a directory holding a mesh named position.exr.
#[test]
fn gbuffer_refuses_a_directory_where_a_file_it_writes_is_the_mesh() {
    let dir = scratch_dir("guard-gbuffer");
    let scene = scene_in(&dir, "position.exr", LAMBERT);
    let mesh = dir.join("position.exr");
    let before = std::fs::read(&mesh).unwrap();
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(&dir)
        .args(["gbuffer", s(&scene), "-o", "."])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr).into_owned();
    assert_refused((run.status.code().unwrap(), String::new(), err), "position.exr", &mesh, &before, 1);
    assert!(!dir.join("normal.exr").exists(), "refused before any file was written");
}

/// `compare --error-map` and `--flip` naming the images compared (exit 4: no comparison).
#[test]
fn compare_refuses_to_write_a_map_over_an_image_it_compares() {
    let dir = scratch_dir("guard-compare");
    let (a, b) = (dir.join("a.exr"), dir.join("b.png"));
    let scene = scene_in(&dir, "plane.obj", LAMBERT);
    let (code, _, err) = shadelab(&["render", s(&scene), "--device", "cpu", "-o", s(&b), "--exr", s(&a)]);
    assert_eq!(code, 0, "{err}");
    let (before_a, before_b) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert_refused(shadelab(&["compare", s(&a), s(&a), "--error-map", s(&a)]), "a.exr", &a, &before_a, 4);
    std::os::unix::fs::symlink("b.png", dir.join("link.png")).unwrap();
    assert_refused(shadelab(&["compare", s(&b), s(&b), "--flip", s(&dir.join("link.png"))]), "link.png", &b, &before_b, 4);
}

/// `diff --heatmap` naming the scene's mesh.
#[test]
fn diff_refuses_a_heatmap_over_the_mesh() {
    let dir = scratch_dir("guard-diff");
    let scene = scene_in(&dir, "mesh.png", LAMBERT);
    let mesh = dir.join("mesh.png");
    let before = std::fs::read(&mesh).unwrap();
    assert_refused(shadelab(&["diff", s(&scene), "--heatmap", s(&mesh)]), "mesh.png", &mesh, &before, 1);
}

/// A directory output (an output set) holding the command's scene is refused before any work.
#[test]
fn sweep_refuses_a_directory_that_holds_its_scene() {
    let dir = scratch_dir("guard-sweep");
    let scene = scene_in(&dir, "plane.obj", LAMBERT);
    let mesh = dir.join("plane.obj");
    let before = std::fs::read(&mesh).unwrap();
    // The first input in name order: the mesh, then the scene.
    assert_refused(shadelab(&["sweep", s(&scene), "--set", "materials.m.albedo=0.2,0.4", "-o", s(&dir)]), "plane.obj", &mesh, &before, 1);
    assert!(!dir.join("00.png").exists());
}
