//! The fuzz targets' corpora and crash reproducers (fuzz/corpus, fuzz/regressions), replayed
//! through the same entry points on every `make test`: an input that once crashed stays fixed.
use std::path::{Path, PathBuf};

fn inputs(target: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let mut files: Vec<PathBuf> = ["corpus", "regressions"]
        .iter()
        .filter_map(|d| std::fs::read_dir(root.join(d).join(target)).ok())
        .flat_map(|r| r.flatten().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

/// Runs `check` on every input of `target` (which must have some).
fn replay(target: &str, mut check: impl FnMut(&Path, &[u8])) {
    let files = inputs(target);
    assert!(!files.is_empty(), "no inputs for {target}");
    for f in files {
        check(&f, &std::fs::read(&f).unwrap());
    }
}

/// A refusal is a message that names the input, not an empty or internal error.
fn clean_error(f: &Path, e: &shadelab::Error, name: &str) {
    let m = e.to_string();
    assert!(m.contains(name), "{}: the error does not name the file: {m}", f.display());
}

#[test]
fn scene_inputs_parse_or_fail_cleanly() {
    replay("scene", |f, data| {
        if let Ok(text) = std::str::from_utf8(data) {
            if let Err(e) = shadelab::scene::Scene::parse(text, Path::new("fuzz.toml")) {
                clean_error(f, &e, "fuzz.toml");
            }
        }
    });
}

#[test]
fn brdf_inputs_parse_or_fail_cleanly() {
    replay("brdf", |f, data| {
        if let Ok(text) = std::str::from_utf8(data) {
            if let Err(e) = shadelab::scene::parse_brdf(text, Path::new("fuzz.toml")) {
                clean_error(f, &e, "fuzz.toml");
            }
        }
    });
}

#[test]
fn obj_inputs_load_valid_meshes_or_fail_cleanly() {
    replay("obj", |f, data| {
        let m = match shadelab::scene::mesh::Mesh::parse(data, Path::new("fuzz.obj")) {
            Ok(m) => m,
            Err(e) => return clean_error(f, &e, "fuzz.obj"),
        };
        assert_eq!(m.positions.len(), m.normals.len(), "{}", f.display());
        assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.positions.len()), "{}", f.display());
        assert!(m.positions.iter().all(|p| p.is_finite()), "{}: a non-finite position", f.display());
        assert!(m.normals.iter().all(|n| n.is_finite()), "{}: a non-finite normal", f.display());
    });
}

#[test]
fn spirv_cache_inputs_are_accepted_only_whole() {
    replay("spirv_cache", |_, data| {
        if let Some(w) = shadelab::vk::compile::decode_entry("fuzz-key", data) {
            assert_eq!(w[0], shadelab::vk::compile::SPIRV_MAGIC);
        }
    });
}

#[test]
fn explorer_file_inputs_parse_and_translate_or_fail_cleanly() {
    replay("explorer_file", |path, data| {
        if let Ok(text) = std::str::from_utf8(data) {
            if let Ok(f) = shadelab::models::brdf_file::file::BrdfFile::parse(text, Path::new("fuzz.brdf")) {
                for p in shadelab::base::precision::Precision::ALL {
                    let code = f.code(p);
                    assert_eq!(code.lines().count(), f.shader.lines().count(), "{}: {p:?}", path.display());
                    assert!(!code.lines().any(|l| l.trim_start().starts_with('#')), "{}: {p:?}", path.display());
                }
            }
        }
    });
}

/// The confinement target's corpus (escape attempts and their mutations): whatever the check
/// passes, the independent scan of the raw words passes too; and the corpus holds refusals
/// as well as passes, so both sides are exercised.
#[test]
fn confine_inputs_are_refused_or_only_compute() {
    use shadelab::models::brdf_file::{confine, file::BrdfFile, translate};
    let sc = shadelab::vk::ShaderCompiler::new(shadelab::pass::shadergen::glsl_sources(), None).unwrap();
    let (mut passed, mut refused) = (0, 0);
    replay("confine", |path, data| {
        let Ok(body) = std::str::from_utf8(data) else { return };
        // A whole .brdf file, or a shader body (as the fuzz target reads them).
        let text = if body.starts_with("analytic") {
            body.to_string()
        } else {
            format!(
                "analytic\n::begin parameters\nfloat rho 0 1 0.5\ncolor c 1 1 1\n::end parameters\n::begin shader\n{body}\n::end shader\n"
            )
        };
        let Ok(f) = BrdfFile::parse(&text, Path::new("fuzz.brdf")) else {
            refused += 1;
            return;
        };
        let Ok(c) = sc.compile_unoptimized("fuzz.comp", &translate::check_module(&f, shadelab::base::precision::Precision::F32)) else {
            refused += 1;
            return;
        };
        match confine::check(&c.spirv, &translate::param_globals(&f)) {
            Ok(()) => {
                passed += 1;
                assert_eq!(confine::raw_scan(&c.spirv), None, "{}", path.display());
            }
            Err(_) => refused += 1,
        }
    });
    assert!(passed > 0 && refused > 0, "passed {passed}, refused {refused}");
}
