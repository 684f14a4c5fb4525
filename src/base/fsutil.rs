//! Race-safe file replacement, for every file shadelab writes: images, reports, the cache's
//! entries (cache.rs) and the pipeline cache. Readers never see half a file, a failed or killed process leaves none, the
//! outputs of one command are renamed into place together, a SIGINT or SIGTERM removes the
//! temporaries (`remove_pending`, called by the CLI's signal handler), and temporaries left by
//! a killed process are removed the next time their file is written. Outputs are checked
//! against the command's inputs by identity (`Inputs`, guard.rs), and directories of outputs
//! are replaced as one set (`OutputSet`, set.rs).
mod guard;
mod set;
pub use guard::{file_id, FileId, Inputs};
pub use set::{OutputSet, MANIFEST};

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Temporaries of this process that are neither renamed nor removed yet.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(|p| p.into_inner())
}

/// Removes every temporary this process has open (for a signal handler: the command is being
/// interrupted; the previous outputs stay as they were).
pub fn remove_pending() {
    for tmp in pending().drain(..) {
        let _ = std::fs::remove_file(tmp);
    }
    set::abandon_all();
}

/// `<path>.tmp.<pid>.<n>`: the temporary of `path` in this process.
fn temp_name(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp.{}.{n}", std::process::id()));
    PathBuf::from(tmp)
}

/// Removes temporaries of `path` left by processes that no longer run (killed before they
/// could clean up). Only where process ids can be checked (/proc), and once per path and
/// process: the pipeline cache is saved after every render, its directory need not be listed
/// each time.
fn remove_stale_temps(path: &Path) {
    static SWEPT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
    {
        let mut swept = SWEPT.lock().unwrap_or_else(|p| p.into_inner());
        if swept.iter().any(|p| p == path) {
            return;
        }
        swept.push(path.to_path_buf());
    }
    let (Some(name), Some(dir)) = (path.file_name().and_then(|n| n.to_str()), path.parent()) else { return };
    let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
    if !Path::new("/proc/self").exists() {
        return;
    }
    let prefix = format!("{name}.tmp.");
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(rest) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else { continue };
        let Some(pid) = rest.split('.').next().and_then(|p| p.parse::<u32>().ok()) else { continue };
        if pid != std::process::id() && !Path::new("/proc").join(pid.to_string()).exists() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Where an output goes, the Unix way: `-` is stdout; a regular file (or a new one) is replaced
/// atomically; an existing symlink is followed (its target is replaced, the link stays); a
/// FIFO or device is written through, never replaced.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Dest {
    Replace(PathBuf),
    Through(PathBuf),
    Stdout,
}

/// The destination of an output path.
pub fn destination(path: &Path) -> std::io::Result<Dest> {
    use std::io::{Error, ErrorKind};
    if path.as_os_str() == "-" {
        return Ok(Dest::Stdout);
    }
    let meta = match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == ErrorKind::NotFound => return Ok(Dest::Replace(path.to_path_buf())),
        Err(e) => return Err(e),
        Ok(m) => m,
    };
    let (path, meta) = if meta.file_type().is_symlink() {
        match std::fs::canonicalize(path) {
            Ok(target) => {
                let m = std::fs::metadata(&target)?;
                (target, m)
            }
            // A dangling link: create what it points to.
            Err(e) if e.kind() == ErrorKind::NotFound => {
                let link = std::fs::read_link(path)?;
                let target = if link.is_absolute() { link } else { path.parent().unwrap_or(Path::new(".")).join(link) };
                return Ok(Dest::Replace(target));
            }
            Err(e) => return Err(e),
        }
    } else {
        (path.to_path_buf(), meta)
    };
    let kind = meta.file_type();
    if kind.is_file() {
        return Ok(Dest::Replace(path));
    }
    if kind.is_dir() {
        return Err(Error::new(ErrorKind::InvalidInput, "is a directory, not a file to write"));
    }
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_socket() {
            return Err(Error::new(ErrorKind::InvalidInput, "is a socket; shadelab writes files, FIFOs, devices or - (stdout)"));
        }
    }
    Ok(Dest::Through(path))
}

/// `-` or an existing FIFO or device (after links): a stream, which has no extension to say
/// the format and is written through.
pub fn is_stream(path: &Path) -> bool {
    matches!(destination(path), Ok(Dest::Stdout | Dest::Through(_)))
}

/// Outputs written all or nothing: `write` streams each into a temporary (a sibling of the
/// file it replaces; in the temporary directory for a stream), `commit` puts them all in
/// place (rename; streams copied through); a batch dropped without `commit` (an error on the
/// way) removes its temporaries, so the previous files stay as they were. Files are not
/// fsynced: the rename is atomic for every reader and against a failed or killed process, and
/// durability across a power loss is left to the file system, as cp and compilers leave it
/// (an fsync took 3 ms per file on the 2-core ext4 machines shadelab is measured on, more than
/// encoding the seed scene's PNG).
#[derive(Default)]
pub struct Batch {
    staged: Vec<(PathBuf, Dest)>,
}

impl Batch {
    pub fn new() -> Batch {
        Batch::default()
    }

    /// Writes `path`'s content into its temporary through `write`. The parent must exist.
    pub fn write(&mut self, path: &Path, write: impl FnOnce(&mut File) -> std::io::Result<()>) -> std::io::Result<()> {
        let dest = destination(path)?;
        let tmp = match &dest {
            Dest::Replace(p) => {
                remove_stale_temps(p);
                temp_name(p)
            }
            Dest::Through(_) | Dest::Stdout => temp_name(&std::env::temp_dir().join("shadelab-output")),
        };
        pending().push(tmp.clone());
        let written = File::create(&tmp).and_then(|mut f| write(&mut f).and_then(|_| f.flush()));
        self.staged.push((tmp, dest));
        written
    }

    /// Puts every output in place, in order: a file is renamed over its target, a stream gets
    /// the bytes copied through.
    pub fn commit(mut self) -> std::io::Result<()> {
        for (tmp, dest) in std::mem::take(&mut self.staged) {
            let placed = match &dest {
                Dest::Replace(path) => std::fs::rename(&tmp, path),
                Dest::Through(path) => File::open(&tmp).and_then(|mut src| {
                    let mut out = std::fs::OpenOptions::new().write(true).open(path)?;
                    std::io::copy(&mut src, &mut out).and_then(|_| out.flush())
                }),
                Dest::Stdout => File::open(&tmp).and_then(|mut src| {
                    let mut out = std::io::stdout().lock();
                    std::io::copy(&mut src, &mut out).and_then(|_| out.flush())
                }),
            };
            if !matches!(dest, Dest::Replace(_)) || placed.is_err() {
                let _ = std::fs::remove_file(&tmp);
            }
            pending().retain(|p| *p != tmp);
            placed?;
        }
        Ok(())
    }
}

impl Drop for Batch {
    fn drop(&mut self) {
        let mut pending = pending();
        for (tmp, _) in self.staged.drain(..) {
            let _ = std::fs::remove_file(&tmp);
            pending.retain(|p| *p != tmp);
        }
    }
}

/// Streams into a temporary sibling through `write`, then renames it over `path`; on any
/// error the temporary is removed. The parent directory must exist.
pub fn write_atomic_with(path: &Path, write: impl FnOnce(&mut File) -> std::io::Result<()>) -> std::io::Result<()> {
    let mut batch = Batch::new();
    batch.write(path, write)?;
    batch.commit()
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
    String::from_utf8(read_input(path, max)?).map_err(|e| {
        std::io::Error::new(std::io::ErrorKind::InvalidData, format!("is not UTF-8 text (byte {})", e.utf8_error().valid_up_to()))
    })
}
