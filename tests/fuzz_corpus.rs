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
fn replay(target: &str, check: impl Fn(&Path, &[u8])) {
    let files = inputs(target);
    assert!(!files.is_empty(), "no inputs for {target}");
    for f in files {
        check(&f, &std::fs::read(&f).unwrap());
    }
}

#[test]
fn scene_inputs_parse_or_fail_cleanly() {
    replay("scene", |_, data| {
        if let Ok(text) = std::str::from_utf8(data) {
            let _ = shadelab::scene::Scene::parse(text, Path::new("fuzz.toml"));
        }
    });
}

#[test]
fn brdf_inputs_parse_or_fail_cleanly() {
    replay("brdf", |_, data| {
        if let Ok(text) = std::str::from_utf8(data) {
            let _ = shadelab::scene::parse_brdf(text, Path::new("fuzz.toml"));
        }
    });
}

#[test]
fn obj_inputs_load_valid_meshes_or_fail_cleanly() {
    replay("obj", |f, data| {
        if let Ok(m) = shadelab::mesh::Mesh::parse(data, Path::new("fuzz.obj")) {
            assert_eq!(m.positions.len(), m.normals.len(), "{}", f.display());
            assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.positions.len()), "{}", f.display());
        }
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
    replay("explorer_file", |_, data| {
        if let Ok(text) = std::str::from_utf8(data) {
            if let Ok(f) = shadelab::explorer::file::BrdfFile::parse(text, Path::new("fuzz.brdf")) {
                for p in shadelab::precision::Precision::ALL {
                    let _ = shadelab::explorer::translate::function(&f, "explorer0", 0, p);
                }
            }
        }
    });
}
