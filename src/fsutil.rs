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

/// Reads a whole input file of at most `max` bytes. Only regular files (or links to them) are
/// read: a directory, FIFO, socket or device is refused by name instead of hanging or growing
/// without bound (`/dev/zero` as a scene), and so is a file over the limit.
pub fn read_input(path: &Path, max: u64) -> std::io::Result<Vec<u8>> {
    use std::io::{Error, ErrorKind, Read};
    let meta = std::fs::metadata(path)?;
    let kind = meta.file_type();
    if !kind.is_file() {
        let what = if kind.is_dir() { "a directory" } else { special_kind(&kind) };
        return Err(Error::new(ErrorKind::InvalidInput, format!("is {what}, not a regular file")));
    }
    if meta.len() > max {
        return Err(Error::new(ErrorKind::InvalidInput, format!("is {} bytes, more than the {max} this input may have", meta.len())));
    }
    let mut data = Vec::with_capacity(meta.len() as usize);
    // Capped again while reading: the file may grow in between.
    File::open(path)?.take(max + 1).read_to_end(&mut data)?;
    if data.len() as u64 > max {
        return Err(Error::new(ErrorKind::InvalidInput, format!("grew past the {max} bytes this input may have while it was read")));
    }
    Ok(data)
}

#[cfg(unix)]
fn special_kind(kind: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_fifo() {
        "a FIFO"
    } else if kind.is_socket() {
        "a socket"
    } else if kind.is_char_device() {
        "a character device"
    } else if kind.is_block_device() {
        "a block device"
    } else {
        "not a regular file"
    }
}

#[cfg(not(unix))]
fn special_kind(_: &std::fs::FileType) -> &'static str {
    "a special file"
}

/// `read_input` as UTF-8 text.
pub fn read_input_text(path: &Path, max: u64) -> std::io::Result<String> {
    String::from_utf8(read_input(path, max)?).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, format!("is not UTF-8 text (byte {})", e.utf8_error().valid_up_to())))
}

/// Whether `output` names the same file as `input` (through links and `..`); `output` need not
/// exist yet.
pub fn is_same_file(input: &Path, output: &Path) -> bool {
    let canonical = |p: &Path| {
        p.canonicalize().ok().or_else(|| {
            let parent = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
            Some(parent.canonicalize().ok()?.join(p.file_name()?))
        })
    };
    matches!((input.canonicalize().ok(), canonical(output)), (Some(a), Some(b)) if a == b)
}
