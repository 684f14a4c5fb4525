//! The on-disk cache shared by compiled SPIR-V (vk/compile.rs), shader objects' driver
//! binaries (vk/shader_object.rs) and parsed meshes (mesh.rs): checksummed entries in one
//! directory, pruned together under one size cap.

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The cache directory: `$SHADELAB_CACHE_DIR` (empty or "off" disables), else the platform's
/// cache directory (the `directories` crate: `$XDG_CACHE_HOME/shadelab/spirv` or
/// `~/.cache/shadelab/spirv` on Linux), else `<temp>/shadelab-<uid>/spirv` where the platform
/// has none. (Named `spirv` for its first kind of entry.)
pub fn default_dir() -> Option<PathBuf> {
    if let Some(v) = std::env::var_os("SHADELAB_CACHE_DIR") {
        return (!v.is_empty() && v != "off").then(|| PathBuf::from(v));
    }
    if let Some(d) = directories::ProjectDirs::from("", "", "shadelab") {
        return Some(d.cache_dir().join("spirv"));
    }
    // SAFETY: getuid has no failure mode.
    let uid = unsafe { libc::getuid() };
    Some(std::env::temp_dir().join(format!("shadelab-{uid}")).join("spirv"))
}

/// The payload of the entry at `path` for `key` (format `magic`), marked used; None where there
/// is none, and where it is damaged (the file is then removed, to be written anew, if its
/// header says it is one of ours).
pub fn read(path: &Path, magic: &[u8; 16], key: &str) -> Option<Vec<u8>> {
    let bytes = std::fs::read(path).ok()?;
    match decode_entry_as(magic, key, &bytes) {
        Some(payload) => {
            touch(path);
            Some(payload.to_vec())
        }
        None => {
            if is_ours(path, &bytes) {
                let _ = std::fs::remove_file(path);
            }
            None
        }
    }
}

/// Writes the entry for `key` at `path` and prunes its directory to the cap; best effort (a
/// cache that cannot be written costs only the time), true where it was written.
pub fn store(path: &Path, magic: &[u8; 16], key: &str, payload: &[u8]) -> bool {
    // A file of someone else's under an entry's name is left alone: the cache only misses.
    if header_of(path).is_some_and(|h| !is_ours(path, &h)) {
        return false;
    }
    let written = crate::base::fsutil::write_atomic_in_new_dirs(path, &encode_entry_as(magic, key, payload)).is_ok();
    if let (true, Some(dir)) = (written, path.parent()) {
        prune(dir, cache_cap_bytes());
    }
    written
}

/// The cache's size cap: `$SHADELAB_CACHE_MAX_MB` MiB, default 64 (about 2,000 entries of
/// ours).
pub fn cache_cap_bytes() -> u64 {
    std::env::var("SHADELAB_CACHE_MAX_MB").ok().and_then(|v| v.parse::<u64>().ok()).unwrap_or(64) << 20
}

/// The extensions of the cache's entries: SPIR-V, shader-object binaries, parsed meshes.
const ENTRY_EXTENSIONS: [&str; 3] = ["spv", "sob", "mesh"];

/// The first bytes of an entry: the format's magic and the checksum.
const HEADER_BYTES: usize = 48;

/// Whether the file at `path`, beginning with `header`, is an entry this cache wrote: named
/// `<64 hex digits>.<entry extension>` (its key) and beginning with a magic of ours,
/// `shadelab-<kind> v<n>\n` (any version, so that entries of older formats are pruned too),
/// then the checksum. A user's `x.mesh` or `y.spv` in the directory is neither.
fn is_ours(path: &Path, header: &[u8]) -> bool {
    let named = path.file_stem().and_then(|s| s.to_str()).is_some_and(|s| s.len() == 64 && s.bytes().all(|b| b.is_ascii_hexdigit()))
        && path.extension().is_some_and(|x| ENTRY_EXTENSIONS.iter().any(|k| x == *k));
    let magic = header.len() >= HEADER_BYTES
        && header.starts_with(b"shadelab-")
        && header[15] == b'\n'
        && header[..15].windows(2).any(|w| w == b" v");
    named && magic
}

/// The first `HEADER_BYTES` of a file (fewer where it is shorter); None where it cannot be read.
fn header_of(path: &Path) -> Option<Vec<u8>> {
    use std::io::Read;
    let mut h = Vec::with_capacity(HEADER_BYTES);
    std::fs::File::open(path).ok()?.take(HEADER_BYTES as u64).read_to_end(&mut h).ok()?;
    Some(h)
}

/// Removes the least recently used entries of `dir` until they total at most `cap` bytes.
/// Only entries of ours (`is_ours`, by name and header) count and go; the headers are read
/// only when the directory is over the cap by its files' names.
pub fn prune(dir: &Path, cap: u64) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut files: Vec<(std::time::SystemTime, u64, PathBuf)> = entries
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| ENTRY_EXTENSIONS.iter().any(|k| x == *k)))
        .filter_map(|e| {
            let m = e.metadata().ok().filter(|m| m.is_file())?;
            Some((m.modified().ok()?, m.len(), e.path()))
        })
        .collect();
    if files.iter().map(|f| f.1).sum::<u64>() <= cap {
        return;
    }
    files.retain(|(_, _, p)| header_of(p).is_some_and(|h| is_ours(p, &h)));
    let mut total: u64 = files.iter().map(|f| f.1).sum();
    files.sort();
    for (_, len, path) in files {
        if total <= cap {
            break;
        }
        if std::fs::remove_file(&path).is_ok() {
            total -= len;
        }
    }
}

/// Marks an entry used: eviction goes by mtime (atime is often not kept).
fn touch(path: &Path) {
    let _ = std::fs::File::options().append(true).open(path).and_then(|f| f.set_modified(std::time::SystemTime::now()));
}

fn entry_checksum(key: &str, payload: &[u8]) -> [u8; 32] {
    let mut h = Sha256::new();
    h.update((key.len() as u64).to_le_bytes());
    h.update(key.as_bytes());
    h.update(payload);
    h.finalize().into()
}

/// A cache entry of format `magic` for `key`: the checksum covers the key, so a valid entry of
/// another key copied under this name is rejected like a bit flip or a truncation.
pub fn encode_entry_as(magic: &[u8; 16], key: &str, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(magic.len() + 32 + payload.len());
    out.extend_from_slice(magic);
    out.extend_from_slice(&entry_checksum(key, payload));
    out.extend_from_slice(payload);
    out
}

/// The payload of a cache entry of format `magic` for `key`, or None for anything else.
pub fn decode_entry_as<'a>(magic: &[u8; 16], key: &str, bytes: &'a [u8]) -> Option<&'a [u8]> {
    let rest = bytes.strip_prefix(magic.as_slice())?;
    let (sum, payload) = (rest.get(..32)?, rest.get(32..)?);
    (sum == entry_checksum(key, payload)).then_some(payload)
}

/// Hex sha256 of length-prefixed fields (no two field lists hash alike).
pub fn key_of(fields: &[&[u8]]) -> String {
    let mut h = Sha256::new();
    for f in fields {
        h.update((f.len() as u64).to_le_bytes());
        h.update(f);
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An entry's file name: a 64-digit key.
    fn entry_name(i: u64, ext: &str) -> String {
        format!("{:064x}.{ext}", i)
    }

    #[test]
    fn the_cache_keeps_its_newest_entries_under_the_cap() {
        let dir = std::env::temp_dir().join(format!("shadelab-prune-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t0 = std::time::SystemTime::now() - std::time::Duration::from_secs(1000);
        let magics: [&[u8; 16]; 3] = [b"shadelab-spv v1\n", b"shadelab-sob v1\n", b"shadelab-msh v1\n"];
        for i in 0..10u64 {
            let k = i as usize % 3;
            let p = dir.join(entry_name(i, ENTRY_EXTENSIONS[k]));
            std::fs::write(&p, encode_entry_as(magics[k], &i.to_string(), &[0u8; 952])).unwrap();
            std::fs::File::options().append(true).open(&p).unwrap().set_modified(t0 + std::time::Duration::from_secs(i)).unwrap();
        }
        std::fs::write(dir.join("other.bin"), vec![0u8; 5000]).unwrap(); // not an entry: kept
        prune(&dir, 4500);
        let mut left: Vec<String> =
            std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
        left.sort();
        let mut want: Vec<String> = (6..10).map(|i| entry_name(i, ENTRY_EXTENSIONS[i as usize % 3])).collect();
        want.push("other.bin".into());
        assert_eq!(left, want);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A user's files with the entries' extensions, older than every entry and over the cap
    /// alone, survive pruning, and so does a file of theirs under an entry's name; the cap
    /// still holds for the entries.
    #[test]
    fn pruning_removes_only_the_caches_own_entries() {
        let dir = std::env::temp_dir().join(format!("shadelab-prune-user-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let old = std::time::SystemTime::now() - std::time::Duration::from_secs(100_000);
        let user = ["x.mesh", "y.spv", "z.sob", &entry_name(99, "mesh")].map(String::from);
        for name in &user {
            let p = dir.join(name);
            std::fs::write(&p, vec![7u8; 9000]).unwrap();
            std::fs::File::options().append(true).open(&p).unwrap().set_modified(old).unwrap();
        }
        for i in 0..4u64 {
            let p = dir.join(entry_name(i, "spv"));
            std::fs::write(&p, encode_entry_as(b"shadelab-spv v1\n", "k", &[0u8; 952])).unwrap();
            std::fs::File::options().append(true).open(&p).unwrap().set_modified(old + std::time::Duration::from_secs(1 + i)).unwrap();
        }
        prune(&dir, 2000);
        for name in &user {
            assert_eq!(std::fs::read(dir.join(name)).unwrap(), vec![7u8; 9000], "{name} survives");
        }
        let entries = (0..4u64).filter(|&i| dir.join(entry_name(i, "spv")).exists()).collect::<Vec<_>>();
        assert_eq!(entries, [2, 3], "the two newest entries of ours fit 2000 bytes");
        // A damaged read removes an entry of ours, never a file of the user's.
        let theirs = dir.join(&user[3]);
        assert!(read(&theirs, b"shadelab-msh v1\n", "k").is_none());
        assert!(theirs.exists());
        assert!(!store(&theirs, b"shadelab-msh v1\n", "k", b"payload"), "not written over");
        assert_eq!(std::fs::read(&theirs).unwrap(), vec![7u8; 9000]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
