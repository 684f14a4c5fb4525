//! One test per class of bad input: the message a user gets names the file, the line and the
//! key, the exit status is 1, nothing panics and no output file is left behind.
mod common;
use common::*;

const GOOD: &str = r#"convention = "exact"
[image]
width = 64
height = 48
[camera]
eye = [0.0, 0.0, 9.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
[[lights]]
position = [-4.0, 4.0, 5.0]
color = [0.3, 0.3, 0.3]
[[objects]]
mesh = "tri.obj"
material = "m"
[materials.m]
shading = "brdf"
[[materials.m.brdfs]]
model = "cook-torrance"
albedo = [0.7, 0.7, 0.7]
roughness = 0.4
r0 = 0.2
"#;

const TRI: &str = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n";

/// Renders `scene` (with `obj` as tri.obj) on the CPU and returns (code, stderr).
fn render(name: &str, scene: &str, obj: &str) -> (i32, String) {
    let dir = scratch_dir(name);
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    std::fs::write(dir.join("tri.obj"), obj).unwrap();
    let out = dir.join("out.png");
    let (code, _, err) = shadelab(&["render", dir.join("scene.toml").to_str().unwrap(), "--device", "cpu", "-o", out.to_str().unwrap()]);
    eprintln!("{name}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    if code != 0 {
        // Nothing but the inputs: no output, no temporary.
        let mut left: Vec<String> =
            std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
        left.sort();
        assert_eq!(left, ["scene.toml", "tri.obj"], "a failed render left files behind");
    }
    (code, err)
}

fn expect(name: &str, scene: &str, obj: &str, needles: &[&str]) {
    let (code, err) = render(name, scene, obj);
    assert_eq!(code, 1, "{name}: expected failure, got {code}: {err}");
    for n in needles {
        assert!(err.contains(n), "{name}: message lacks {n:?}:\n{err}");
    }
}

#[test]
fn the_good_scene_renders() {
    let (code, err) = render("good", GOOD, TRI);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn malformed_toml_names_file_and_line() {
    let bad = GOOD.replace("height = 48", "height = = 48");
    expect("malformed", &bad, TRI, &["scene.toml:4:"]);
}

#[test]
fn unknown_key_is_rejected_with_its_name() {
    let bad = GOOD.replace("height = 48", "height = 48\nheigth = 48");
    expect("unknown-key", &bad, TRI, &["scene.toml:5:", "heigth"]);
}

#[test]
fn unknown_shading_lists_the_valid_ones() {
    let bad = GOOD.replace("shading = \"brdf\"", "shading = \"blinn\"");
    expect("unknown-shading", &bad, TRI, &["scene.toml:16:", "materials.m.shading", "unknown shading \"blinn\"", "\"phong\""]);
}

#[test]
fn unknown_model_lists_the_valid_ones() {
    let bad = GOOD.replace("model = \"cook-torrance\"", "model = \"blinn-phong\"");
    expect("unknown-model", &bad, TRI, &["scene.toml:18:", "materials.m.brdfs[0].model", "\"oren-nayar\""]);
}

#[test]
fn key_of_another_model_is_rejected() {
    let bad = GOOD.replace("r0 = 0.2", "r0 = 0.2\nsigma2 = 0.3");
    expect("foreign-key", &bad, TRI, &["scene.toml:22:", "`sigma2` does not belong to model = \"cook-torrance\""]);
}

#[test]
fn missing_mesh_file() {
    let bad = GOOD.replace("tri.obj", "nowhere.obj");
    expect("missing-mesh", &bad, TRI, &["nowhere.obj", "not found"]);
}

#[test]
fn obj_with_an_out_of_range_index() {
    expect("bad-index", GOOD, "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 7\n", &["tri.obj: line 4:", "vertex 7", "3 vertices"]);
}

#[test]
fn empty_mesh() {
    expect("empty-mesh", GOOD, "# nothing here\n", &["tri.obj", "empty mesh"]);
}

#[test]
fn zero_size_image() {
    let bad = GOOD.replace("width = 64", "width = 0");
    expect("zero-size", &bad, TRI, &["scene.toml:3:", "image.width", "got 0"]);
}

#[test]
fn nan_roughness() {
    let bad = GOOD.replace("roughness = 0.4", "roughness = nan");
    expect("nan-roughness", &bad, TRI, &["scene.toml:20:", "materials.m.brdfs[0].roughness", "got NaN"]);
}

#[test]
fn negative_roughness() {
    let bad = GOOD.replace("roughness = 0.4", "roughness = -0.4");
    expect("negative-roughness", &bad, TRI, &["scene.toml:20:", "roughness", "1e-4..=100", "got -0.4"]);
}

#[test]
fn missing_required_key() {
    let bad = GOOD.replace("r0 = 0.2\n", "");
    expect("missing-r0", &bad, TRI, &["missing key `materials.m.brdfs[0].r0`"]);
}

#[test]
fn unknown_material_reference() {
    let bad = GOOD.replace("material = \"m\"", "material = \"steel\"");
    expect("unknown-material", &bad, TRI, &["scene.toml:14:", "no material \"steel\" (defined: m)"]);
}

#[test]
fn integer_values_are_accepted_for_numbers() {
    let ok = GOOD.replace("roughness = 0.4", "roughness = 1");
    assert_eq!(render("integer", &ok, TRI).0, 0);
}

#[test]
fn eval_rejects_a_zero_direction() {
    let dir = scratch_dir("eval-zero");
    let f = dir.join("brdf.toml");
    std::fs::write(&f, "[brdf]\nmodel = \"lambert\"\nalbedo = [1, 1, 1]\n").unwrap();
    let (code, _, err) = shadelab(&["eval", f.to_str().unwrap(), "--l=0,0,0", "--v=0,0,1", "--n=0,0,1"]);
    assert_ne!(code, 0);
    assert!(err.contains("zero vector"), "{err}");
}

#[test]
fn special_files_are_refused_by_name_not_read() {
    // A scene that is a character device (it would never end), or a FIFO (it would block).
    let (code, _, err) =
        shadelab(&["render", "/dev/zero", "--device", "cpu", "-o", scratch_dir("dev-zero").join("o.png").to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("/dev/zero: is a character device, not a regular file"), "{err}");
    let dir = scratch_dir("fifo-scene");
    let fifo = dir.join("scene.toml");
    let _ = std::fs::remove_file(&fifo);
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let (code, _, err) = shadelab(&["render", fifo.to_str().unwrap(), "--device", "cpu", "-o", dir.join("o.png").to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("is a FIFO, not a regular file"), "{err}");
    // A mesh path that is a directory.
    expect("mesh-dir", &GOOD.replace("tri.obj", "."), TRI, &["is a directory, not a regular file"]);
}

#[test]
fn an_obj_material_library_is_never_opened() {
    // The mtllib is a FIFO: opening it would block the render forever.
    let dir = scratch_dir("mtllib-fifo");
    std::fs::write(dir.join("scene.toml"), GOOD).unwrap();
    std::fs::write(dir.join("tri.obj"), format!("mtllib lib.mtl\n{TRI}")).unwrap();
    let _ = std::fs::remove_file(dir.join("lib.mtl"));
    assert!(std::process::Command::new("mkfifo").arg(dir.join("lib.mtl")).status().unwrap().success());
    let out = dir.join("out.png");
    let (code, _, err) = shadelab(&["render", dir.join("scene.toml").to_str().unwrap(), "--device", "cpu", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.is_file());
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let dir = scratch_dir("output-is-input");
    // A scene file named like a PNG, and a mesh named like an EXR.
    let scene = dir.join("scene.png");
    std::fs::write(&scene, GOOD.replace("tri.obj", "tri.exr")).unwrap();
    std::fs::write(dir.join("tri.exr"), TRI).unwrap();
    for device in ["cpu", "gpu"] {
        let (code, _, err) = shadelab(&["render", scene.to_str().unwrap(), "--device", device, "-o", scene.to_str().unwrap()]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("is an input of this render"), "{err}");
        let via_dots = dir.join("..").join(dir.file_name().unwrap()).join("tri.exr");
        let out = dir.join("o.png");
        let (code, _, err) = shadelab(&[
            "render",
            scene.to_str().unwrap(),
            "--device",
            device,
            "-o",
            out.to_str().unwrap(),
            "--exr",
            via_dots.to_str().unwrap(),
        ]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("is an input of this render"), "{err}");
    }
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), GOOD.replace("tri.obj", "tri.exr"), "the scene survives");
    assert_eq!(std::fs::read_to_string(dir.join("tri.exr")).unwrap(), TRI, "the mesh survives");
}

/// Values that parse as numbers but would overflow some precision's intermediates: each is
/// refused with its file, line and key, and the reason (the numeric contract).
#[test]
fn values_outside_the_numeric_contract_are_refused_with_the_reason() {
    let on = GOOD.replace(
        "model = \"cook-torrance\"\nalbedo = [0.7, 0.7, 0.7]\nroughness = 0.4\nr0 = 0.2\n",
        "model = \"oren-nayar\"\nalbedo = [0.7, 0.7, 0.7]\nsigma2 = 0.5\n",
    );
    let phong = "[materials.m]\nshading = \"phong\"\nambient = [0.1, 0.1, 0.1]\ndiffuse = [0.5, 0.5, 0.5]\nspecular = [0.5, 0.5, 0.5]\nshininess = 2.0\n";
    let phong_scene = format!("{}{phong}", &GOOD[..GOOD.find("[materials.m]").unwrap()]);
    let cases: Vec<(&str, String, &str)> = vec![
        ("sigma2", on.replace("sigma2 = 0.5", "sigma2 = 1e39"), "materials.m.brdfs[0].sigma2"),
        ("denominator", GOOD.replace("r0 = 0.2", "r0 = 0.2\ndenominator = 1e-300"), "denominator"),
        ("shininess-f16", phong_scene.replace("shininess = 2.0", "shininess = 65504"), "shininess"),
        ("shininess-tiny", phong_scene.replace("shininess = 2.0", "shininess = 1e-300"), "shininess"),
        ("light-color", GOOD.replace("color = [0.3, 0.3, 0.3]", "color = [1e300, 0.3, 0.3]"), "lights[0].color"),
        ("albedo", GOOD.replace("albedo = [0.7, 0.7, 0.7]", "albedo = [1e300, 0.7, 0.7]"), "albedo"),
        ("light-far", GOOD.replace("position = [-4.0, 4.0, 5.0]", "position = [1e20, 1e20, 1e20]"), "lights[0].position"),
        ("scale", GOOD.replace("material = \"m\"", "material = \"m\"\nscale = 1e300"), "objects[0].scale"),
        ("roughness-tiny", GOOD.replace("roughness = 0.4", "roughness = 1e-300"), "roughness"),
    ];
    for (name, scene, key) in cases {
        let (code, err) = render(name, &scene, TRI);
        assert_eq!(code, 1, "{name}: {err}");
        assert!(err.contains("scene.toml:") && err.contains(key) && (err.contains("must") || err.contains("expected")), "{name}: {err}");
        assert!(err.contains("f32") || err.contains("f16") || err.contains("1e-3..=1e3"), "{name}: the reason names the precision: {err}");
    }
    // A mesh vertex beyond the coordinate bound.
    expect("vertex-far", GOOD, "v -1 -1 0\nv 1e30 -1 0\nv 0 1 0\nf 1 2 3\n", &["tri.obj", "vertex 2", "+-1e6"]);
}

#[test]
fn messages_name_where_the_problem_is() {
    // A missing mesh names the scene line that names it.
    let (code, err) = render("mesh-origin", &GOOD.replace("tri.obj", "nowhere.obj"), TRI);
    assert_eq!(code, 1);
    assert!(err.contains("nowhere.obj: mesh file not found (named at ") && err.contains("scene.toml:13:8: objects[0].mesh"), "{err}");
    // A heatmap that is not a PNG is refused before any work.
    let dir = scratch_dir("heatmap-exr");
    std::fs::write(dir.join("scene.toml"), GOOD).unwrap();
    std::fs::write(dir.join("tri.obj"), TRI).unwrap();
    let (code, _, err) = shadelab(&["diff", dir.join("scene.toml").to_str().unwrap(), "--heatmap", dir.join("h.exr").to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("name it *.png"), "{err}");
    // A direction near f64's range is normalised, not turned into zero.
    std::fs::write(dir.join("b.toml"), "[brdf]\nmodel = \"lambert\"\nalbedo = [0.5, 0.5, 0.5]\n").unwrap();
    let (code, out, err) =
        shadelab(&["eval", dir.join("b.toml").to_str().unwrap(), "--l=1e308,1e308,1e308", "--v=0,0,1", "--n=0,0,1", "--cpu-only"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("L = [0.57735026918962"), "{out}");
}

#[test]
fn a_malformed_driver_manifest_is_named_as_such() {
    let dir = scratch_dir("bad-icd");
    let icd = dir.join("icd.json");
    std::fs::write(&icd, "{ not json").unwrap();
    std::fs::write(dir.join("scene.toml"), GOOD).unwrap();
    std::fs::write(dir.join("tri.obj"), TRI).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["render", dir.join("scene.toml").to_str().unwrap(), "-o", dir.join("o.png").to_str().unwrap()])
        .env("VK_DRIVER_FILES", &icd)
        .env_remove("SHADELAB_VALIDATION")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("driver manifest") && err.contains("icd.json"), "{err}");
}

#[test]
fn obj_errors_name_their_line() {
    expect("obj-bad-number", GOOD, "v 1 x 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n", &["tri.obj: line 1:", "`v` needs 3 or more numbers"]);
    expect(
        "obj-bad-normal",
        GOOD,
        "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//5\n",
        &["tri.obj: line 5:", "normal 5", "1 normals"],
    );
    let dir = scratch_dir("obj-not-utf8");
    std::fs::write(dir.join("scene.toml"), GOOD).unwrap();
    std::fs::write(dir.join("tri.obj"), b"v -1 -1 0\nv 1 -1 0\n\xff\xfe\nf 1 2 3\n").unwrap();
    let (code, _, err) =
        shadelab(&["render", dir.join("scene.toml").to_str().unwrap(), "--device", "cpu", "-o", dir.join("o.png").to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("tri.obj: line 3: not UTF-8 text"), "{err}");
}

#[test]
fn type_errors_name_the_key() {
    expect(
        "type-width",
        &GOOD.replace("width = 64", "width = \"64\""),
        TRI,
        &["scene.toml:3:", "image.width: invalid type: string \"64\""],
    );
    expect("type-color", &GOOD.replace("color = [0.3, 0.3, 0.3]", "color = \"grey\""), TRI, &["lights[0].color: invalid type"]);
    expect("type-brdf", &GOOD.replace("roughness = 0.4", "roughness = \"rough\""), TRI, &["materials.m.brdfs[0].roughness"]);
}
