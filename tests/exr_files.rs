//! The EXR files shadelab writes, read back with the exr crate: scanline blocks with ZIP
//! compression; the render's R G B A; the G-buffer's one multi-channel file (P, N, Z,
//! materialId, A) whose values are the G-buffer's and whose header carries the camera.
mod common;
use common::*;
use exr::prelude::*;
use std::path::PathBuf;

fn scene(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes").join(name)
}

fn read(path: &std::path::Path) -> FlatImage {
    read_all_flat_layers_from_file(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `gbuffer SCENE -o FILE.exr` of an exact-convention scene (in scratch directory `dir`),
/// read back.
fn gbuffer_exr(dir: &str, path: &std::path::Path) -> FlatImage {
    let out = scratch_dir(dir).join("gb.exr");
    let (code, _, err) = shadelab(&["gbuffer", path.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    read(&out)
}

fn channel<'a>(layer: &'a Layer<AnyChannels<FlatSamples>>, name: &str) -> &'a AnyChannel<FlatSamples> {
    layer.channel_data.list.iter().find(|c| c.name.to_string() == name).unwrap_or_else(|| panic!("no channel {name}"))
}

#[test]
fn the_render_exr_is_scanline_zip_rgba() {
    let dir = scratch_dir("exr-render");
    let (png, exr) = (dir.join("r.png"), dir.join("r.exr"));
    let (code, _, err) = shadelab(&[
        "render",
        scene("lambert.toml").to_str().unwrap(),
        "--device",
        "cpu",
        "-o",
        png.to_str().unwrap(),
        "--exr",
        exr.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let img = read(&exr);
    let layer = &img.layer_data[0];
    let names: Vec<String> = layer.channel_data.list.iter().map(|c| c.name.to_string()).collect();
    assert_eq!(names, ["A", "B", "G", "R"]);
    assert_eq!(layer.encoding.compression, Compression::ZIP16);
    assert_eq!(layer.encoding.blocks, Blocks::ScanLines);
    // A is coverage: some 1, some 0.
    let a: Vec<f32> = layer.channel_data.list[0].sample_data.values_as_f32().collect();
    assert!(a.contains(&1.0) && a.contains(&0.0));
}

#[test]
fn the_gbuffer_exr_holds_every_channel_and_the_camera() {
    let path = scene("two-lights.toml");
    let img = gbuffer_exr("exr-gbuffer", &path);
    let layer = &img.layer_data[0];
    let chan = |n: &str| channel(layer, n);
    let attrs = &layer.attributes;
    assert!(attrs.world_to_camera.is_some(), "worldToCamera");
    assert!(attrs.software_name.as_ref().is_some_and(|s| s.to_string().starts_with("shadelab")));
    for key in ["convention", "projection", "focalPx", "principalPx", "precision", "device"] {
        assert!(attrs.other.contains_key(&Text::from(key)), "attribute {key}");
    }
    // The values are the G-buffer's.
    let p = shadelab::scene::pipeline::prepare(&path).unwrap();
    let g = &p.gbuffer;
    let f = |n: &str| chan(n).sample_data.values_as_f32().collect::<Vec<f32>>();
    let (px, nz, z, a) = (f("P.X"), f("N.Z"), f("Z"), f("A"));
    let ids: Vec<u32> = match &chan("materialId").sample_data {
        FlatSamples::U32(v) => v.clone(),
        other => panic!("materialId is {other:?}"),
    };
    assert_eq!(a.iter().filter(|&&x| x == 1.0).count(), g.covered_count());
    for (&i, t) in g.index.iter().zip(&g.texels) {
        let i = i as usize;
        assert_eq!((px[i], nz[i], z[i], ids[i], a[i]), (t.position[0], t.normal[2], t.depth, t.material, 1.0));
    }
    // worldToCamera maps the eye to the origin (Imath's row-vector convention).
    let m = attrs.world_to_camera.unwrap();
    let e = p.scene.camera.eye.as_vec3();
    let o: Vec<f32> = (0..3).map(|j| e.x * m[j] + e.y * m[4 + j] + e.z * m[8 + j] + m[12 + j]).collect();
    assert!(o.iter().all(|c| c.abs() < 1e-4), "{o:?}");
}

#[test]
fn world_to_ndc_takes_each_position_to_its_pixel() {
    let img = gbuffer_exr("exr-ndc", &scene("two-lights.toml"));
    let layer = &img.layer_data[0];
    let m = layer.attributes.world_to_normalized_device.expect("worldToNDC on the exact convention");
    let chan = |n: &str| -> Vec<f32> { channel(layer, n).sample_data.values_as_f32().collect() };
    let (px, py, pz, a) = (chan("P.X"), chan("P.Y"), chan("P.Z"), chan("A"));
    let (w, h) = (layer.size.0, layer.size.1);
    let mut checked = 0;
    for i in (0..w * h).filter(|&i| a[i] == 1.0) {
        let p = [px[i] as f64, py[i] as f64, pz[i] as f64, 1.0];
        let q: Vec<f64> = (0..4).map(|j| (0..4).map(|k| p[k] * m[4 * k + j] as f64).sum()).collect();
        let (sx, sy) = ((q[0] / q[3] + 1.0) / 2.0 * w as f64, (1.0 - q[1] / q[3]) / 2.0 * h as f64);
        // The pixel centre the texel was sampled at (f32 positions: well within a pixel).
        let (cx, cy) = ((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
        assert!((sx - cx).abs() < 1e-2 && (sy - cy).abs() < 1e-2, "pixel {i}: ({sx}, {sy}) vs ({cx}, {cy})");
        checked += 1;
    }
    assert!(checked > 1000, "{checked} covered pixels");
}

#[test]
fn a_render_exr_and_png_carry_the_renders_facts() {
    use sha2::Digest;
    let dir = scratch_dir("exr-facts");
    let (png, exr) = (dir.join("r.png"), dir.join("r.exr"));
    let path = scene("two-lights.toml");
    let (code, _, err) = shadelab(&["render", path.to_str().unwrap(), "-o", png.to_str().unwrap(), "--exr", exr.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let img = read(&exr);
    let attrs = &img.layer_data[0].attributes;
    assert!(attrs.world_to_camera.is_some() && attrs.world_to_normalized_device.is_some());
    let p = shadelab::scene::pipeline::prepare(&path).unwrap();
    let c = &p.scene.camera;
    // Typed v2f, as OpenEXR has them, with the scene's values.
    let v2f = |k: &str| match attrs.other.get(&Text::from(k)) {
        Some(AttributeValue::FloatVec2(v)) => [v.0, v.1],
        other => panic!("{k}: {other:?}"),
    };
    assert_eq!(v2f("focalPx"), c.focal.map(|v| v as f32));
    assert_eq!(v2f("principalPx"), c.principal.map(|v| v as f32));
    let text = |k: &str| match attrs.other.get(&Text::from(k)) {
        Some(AttributeValue::Text(t)) => t.to_string(),
        other => panic!("{k}: {other:?}"),
    };
    let hash = format!("sha256:{:x}", sha2::Sha256::digest(std::fs::read(&path).unwrap()));
    assert_eq!(text("sceneHash"), hash);
    assert_eq!(text("sceneFile"), "two-lights.toml");
    for k in ["precision", "device", "driver", "models", "renderTimeMs"] {
        assert!(!text(k).is_empty(), "{k}");
    }
    // The PNG: the same facts as tEXt, and gAMA/cHRM beside its sRGB chunk.
    let d = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap())).read_info().unwrap();
    let info = d.info();
    assert!(info.srgb.is_some());
    assert_eq!(info.gama_chunk.map(|g| g.into_scaled()), Some(45455));
    assert!(info.chrm_chunk.is_some());
    let t: Vec<(&str, &str)> = info.uncompressed_latin1_text.iter().map(|c| (c.keyword.as_str(), c.text.as_str())).collect();
    assert!(t.contains(&("sceneHash", hash.as_str())), "{t:?}");
}
