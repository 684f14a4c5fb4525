//! Crash- and race-safe file replacement, for every file shadelab writes: images, reports,
//! the SPIR-V and pipeline caches. Readers never see half a file, and a failure leaves none.
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Streams into a temporary sibling through `write`, then renames it over `path`; on any
/// error the temporary is removed. The parent directory must exist.
pub fn write_atomic_with(path: &Path, write: impl FnOnce(&mut File) -> std::io::Result<()>) -> std::io::Result<()> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp.{}.{n}", std::process::id()));
    let tmp = PathBuf::from(tmp);
    File::create(&tmp)
        .and_then(|mut f| write(&mut f).and_then(|_| f.flush()))
        .and_then(|_| std::fs::rename(&tmp, path))
        .inspect_err(|_| {
            let _ = std::fs::remove_file(&tmp);
        })
}

pub fn write_atomic(path: &Path, data: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |f| f.write_all(data))
}

/// `write_atomic`, creating the parent directories first (cache files).
pub fn write_atomic_in_new_dirs(path: &Path, data: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    write_atomic(path, data)
}
