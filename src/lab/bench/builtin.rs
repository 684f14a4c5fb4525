//! The project's scenes and meshes, built into the binary.
use crate::Result;
use std::path::PathBuf;

/// The project's scenes and meshes, built into the binary: `bench` without scene arguments
/// measures these wherever it runs.
const BUILTIN: &[(&str, &str)] = &[
    ("scenes/cook-torrance.toml", include_str!("../../../assets/scenes/cook-torrance.toml")),
    ("scenes/demo.toml", include_str!("../../../assets/scenes/demo.toml")),
    ("scenes/heavy.toml", include_str!("../../../assets/scenes/heavy.toml")),
    ("scenes/lambert.toml", include_str!("../../../assets/scenes/lambert.toml")),
    ("scenes/oren-nayar.toml", include_str!("../../../assets/scenes/oren-nayar.toml")),
    ("scenes/phong.toml", include_str!("../../../assets/scenes/phong.toml")),
    ("scenes/principled.toml", include_str!("../../../assets/scenes/principled.toml")),
    ("scenes/two-lights.toml", include_str!("../../../assets/scenes/two-lights.toml")),
    ("teapot.obj", include_str!("../../../assets/teapot.obj")),
    ("plane.obj", include_str!("../../../assets/plane.obj")),
];

/// The built-in scenes written into a fresh directory (removed when the guard drops), and
/// their paths.
pub struct BuiltinScenes {
    pub dir: PathBuf,
    pub scenes: Vec<PathBuf>,
}

impl BuiltinScenes {
    pub fn write() -> Result<BuiltinScenes> {
        let dir = std::env::temp_dir().join(format!("shadelab-scenes-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("scenes")).map_err(|e| crate::Error::io(&dir, e))?;
        let mut scenes = Vec::new();
        for (name, text) in BUILTIN {
            let p = dir.join(name);
            std::fs::write(&p, text).map_err(|e| crate::Error::io(&p, e))?;
            if name.ends_with(".toml") {
                scenes.push(p);
            }
        }
        Ok(BuiltinScenes { dir, scenes })
    }
}

impl Drop for BuiltinScenes {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

#[cfg(test)]
mod tests {
    /// The built-in scenes load with their meshes wherever the binary runs.
    #[test]
    fn builtin_scenes_load_with_their_meshes() {
        let b = super::BuiltinScenes::write().unwrap();
        assert_eq!(b.scenes.len(), 8);
        for p in &b.scenes {
            let s = crate::scene::Scene::load(p).unwrap();
            assert!(s.objects.iter().all(|o| o.mesh.is_file()), "{}", p.display());
        }
        let dir = b.dir.clone();
        drop(b);
        assert!(!dir.exists(), "removed with the guard");
    }
}
