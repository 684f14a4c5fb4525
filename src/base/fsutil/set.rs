//! Output sets written all or nothing: a command that writes a directory of files (sweep,
//! explore, stress --report, bench --report) builds the whole set in a temporary directory
//! beside its target and swaps it in at the end. Until then the previous set stays as it
//! was; an error drops the temporary directory, and so does SIGINT or SIGTERM (the CLI's
//! handler calls `fsutil::remove_pending`).
//!
//! A set owns what it wrote: each set leaves a manifest (`.shadelab-set`, the names it wrote).
//! A target directory is replaced only when everything in it is named by that manifest or is a
//! file the new set writes (a directory from before manifests); anything else, a user's notes
//! or a mesh, is refused before any work, as the swap would delete it. Merging only the set's
//! files instead would make the set half-replaceable again, which is what this prevents.
use super::guard::Inputs;
use crate::{Error, Result};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// The manifest's name, and its first line.
pub const MANIFEST: &str = ".shadelab-set";
const MANIFEST_HEADER: &str = "shadelab output set v1";

/// Temporary directories of sets under construction (for the signal handler).
static BUILDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn building() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    BUILDING.lock().unwrap_or_else(|p| p.into_inner())
}

/// Removes every set under construction, leaving the previous sets as they are; the lock is
/// kept, so that no swap starts after (the process is about to exit).
pub(super) fn abandon_all() {
    let mut sets = building();
    for tmp in sets.drain(..) {
        discard(&tmp);
    }
    std::mem::forget(sets);
}

/// Renamed out of the way first, so that a writer still running cannot fill it again.
fn discard(tmp: &Path) {
    let name = tmp.file_name().map_or_else(String::new, |n| n.to_string_lossy().replace(".shadelab-new.", ".shadelab-del."));
    let trash = tmp.with_file_name(name);
    let doomed = if std::fs::rename(tmp, &trash).is_ok() { trash } else { tmp.to_path_buf() };
    let _ = std::fs::remove_dir_all(doomed);
}

/// `.<name>.shadelab-<what>.<pid>.<n>` beside `target`.
fn sibling(target: &Path, what: &str, n: u64) -> PathBuf {
    let name = target.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    target.with_file_name(format!(".{name}.shadelab-{what}.{}.{n}", std::process::id()))
}

fn io(path: &Path, e: std::io::Error) -> Error {
    Error::io(path, e)
}

/// One output set under construction: write into `dir()`, then `commit`.
#[derive(Debug)]
pub struct OutputSet {
    target: PathBuf,
    tmp: PathBuf,
    done: bool,
}

impl OutputSet {
    /// Checks `target` (no input of the command in it, nothing in it the set does not own:
    /// `expected` names the files the set will write, as far as known) and makes the temporary
    /// directory. Nothing else is touched.
    pub fn begin(target: &Path, inputs: &Inputs, expected: &[String]) -> Result<OutputSet> {
        let target = resolve(target)?;
        remove_stale(&target);
        inputs.check_tree(&target)?;
        removable(&target, expected)?;
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let tmp = sibling(&target, "new", COUNTER.fetch_add(1, Ordering::Relaxed));
        let mut sets = building();
        std::fs::create_dir(&tmp).map_err(|e| io(&tmp, e))?;
        sets.push(tmp.clone());
        Ok(OutputSet { target, tmp, done: false })
    }

    /// Where the set's files are written.
    pub fn dir(&self) -> &Path {
        &self.tmp
    }

    /// The directory the set replaces (absolute, links resolved).
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Carries the files of the target that this set has not written into it (hard links,
    /// else copies): for a set that rebuilds only part of its predecessor. (`begin` has
    /// refused a target holding anything but files of sets.)
    pub fn keep_previous(&self) -> Result<()> {
        for n in entries(&self.target).unwrap_or_default() {
            let (from, to) = (self.target.join(&n), self.tmp.join(&n));
            if n == MANIFEST || to.exists() || !std::fs::symlink_metadata(&from).is_ok_and(|m| m.is_file()) {
                continue;
            }
            std::fs::hard_link(&from, &to).or_else(|_| std::fs::copy(&from, &to).map(|_| ())).map_err(|e| io(&from, e))?;
        }
        Ok(())
    }

    /// Writes the manifest and swaps the set in; the previous set is removed.
    pub fn commit(mut self) -> Result<()> {
        let names = entries(&self.tmp).map_err(|e| io(&self.tmp, e))?;
        let mut manifest = format!("{MANIFEST_HEADER}\n");
        names.iter().for_each(|n| manifest.extend([n.as_str(), "\n"]));
        super::write_atomic(&self.tmp.join(MANIFEST), manifest.as_bytes()).map_err(|e| io(&self.tmp, e))?;
        let old = removable(&self.target, &names)?;
        if let Ok(m) = std::fs::metadata(&self.target) {
            let _ = std::fs::set_permissions(&self.tmp, m.permissions());
        }
        let aside = self.swap()?;
        self.done = true;
        match aside {
            Some(aside) => remove_old(&self.target, &aside, &old),
            None => Ok(()),
        }
    }

    /// Puts the new set in place; where a previous one was, returns where it went. Under the
    /// lock: the signal handler sees the set either building or done, never half swapped.
    fn swap(&self) -> Result<Option<PathBuf>> {
        let mut sets = building();
        let aside = if self.target.exists() {
            if !two_renames() && exchange(&self.tmp, &self.target) {
                Some(self.tmp.clone())
            } else {
                let aside = sibling(&self.target, "old", 0);
                std::fs::rename(&self.target, &aside).map_err(|e| io(&self.target, e))?;
                if let Err(e) = std::fs::rename(&self.tmp, &self.target) {
                    let _ = std::fs::rename(&aside, &self.target);
                    return Err(io(&self.target, e));
                }
                Some(aside)
            }
        } else {
            std::fs::rename(&self.tmp, &self.target).map_err(|e| io(&self.target, e))?;
            None
        };
        sets.retain(|p| *p != self.tmp);
        Ok(aside)
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        if !self.done {
            let mut sets = building();
            sets.retain(|p| *p != self.tmp);
            discard(&self.tmp);
        }
    }
}

/// The tests take the path of systems without an atomic exchange too.
#[cfg(test)]
static TWO_RENAMES: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn two_renames() -> bool {
    #[cfg(test)]
    return TWO_RENAMES.load(Ordering::Relaxed);
    #[cfg(not(test))]
    false
}

/// Swaps two paths atomically (Linux's renameat2 RENAME_EXCHANGE); false where the system or
/// the file system cannot.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn exchange(a: &Path, b: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let (Ok(a), Ok(b)) = (std::ffi::CString::new(a.as_os_str().as_bytes()), std::ffi::CString::new(b.as_os_str().as_bytes())) else {
        return false;
    };
    // SAFETY: two valid NUL-terminated paths.
    unsafe { libc::renameat2(libc::AT_FDCWD, a.as_ptr(), libc::AT_FDCWD, b.as_ptr(), libc::RENAME_EXCHANGE) == 0 }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn exchange(_: &Path, _: &Path) -> bool {
    false
}

/// The target as an absolute path with links resolved (a link to a directory: the set
/// replaces what it points to); its parent is created where missing.
fn resolve(target: &Path) -> Result<PathBuf> {
    let abs = std::path::absolute(target).map_err(|e| io(target, e))?;
    match std::fs::canonicalize(&abs) {
        // Replacing the directory a shell stands in would leave the shell in a removed one.
        Ok(p) if std::env::current_dir().and_then(|d| d.canonicalize()).is_ok_and(|d| d.starts_with(&p)) => {
            let why = "is the current directory (or holds it), which an output set would replace: name a subdirectory";
            return Err(io(target, std::io::Error::new(std::io::ErrorKind::InvalidInput, why)));
        }
        Ok(p) if p.is_dir() => return Ok(p),
        Ok(_) => return Err(io(target, std::io::Error::new(std::io::ErrorKind::InvalidInput, "is not a directory"))),
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(target, e)),
        Err(_) => {}
    }
    let (Some(parent), Some(name)) = (abs.parent(), abs.file_name()) else {
        return Err(io(target, std::io::Error::new(std::io::ErrorKind::InvalidInput, "cannot be replaced")));
    };
    std::fs::create_dir_all(parent).map_err(|e| io(parent, e))?;
    Ok(std::fs::canonicalize(parent).map_err(|e| io(parent, e))?.join(name))
}

/// The names in a directory, sorted.
fn entries(dir: &Path) -> std::io::Result<Vec<String>> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir)?.map(|e| e.map(|e| e.file_name().to_string_lossy().into_owned())).collect::<std::io::Result<_>>()?;
    v.sort();
    Ok(v)
}

/// The names the manifest in `dir` lists; None where it has none, or one not of ours.
fn manifest(dir: &Path) -> Option<Vec<String>> {
    let text = super::read_input_text(&dir.join(MANIFEST), 1 << 20).ok()?;
    let mut lines = text.lines();
    (lines.next() == Some(MANIFEST_HEADER)).then(|| lines.map(str::to_string).collect())
}

/// The entries of `target` the set may remove (all of them), or the refusal naming those it
/// may not: anything neither in its manifest nor in `owned`, and any directory.
fn removable(target: &Path, owned: &[String]) -> Result<Vec<String>> {
    let names = match entries(target) {
        Ok(n) => n,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(io(target, e)),
    };
    let listed = manifest(target);
    let ours = |n: &String| {
        let file = std::fs::symlink_metadata(target.join(n)).is_ok_and(|m| !m.is_dir());
        let in_manifest = listed.as_ref().is_some_and(|l| n == MANIFEST || l.contains(n));
        file && (in_manifest || owned.contains(n))
    };
    let foreign: Vec<String> = names.iter().filter(|n| !ours(n)).cloned().collect();
    if !foreign.is_empty() {
        return Err(Error::ForeignFiles { dir: target.to_path_buf(), files: shorten(foreign) });
    }
    Ok(names)
}

/// At most five names, then how many more.
fn shorten(mut v: Vec<String>) -> Vec<String> {
    if v.len() > 5 {
        let more = v.len() - 5;
        v.truncate(5);
        v.push(format!("and {more} more"));
    }
    v
}

/// Removes the previous set (moved to `aside`): the names checked before the swap, then the
/// directory. Anything that appeared in it since is kept, in `.<target>.shadelab-kept.*`, and
/// said.
fn remove_old(target: &Path, aside: &Path, names: &[String]) -> Result<()> {
    for n in names {
        let _ = std::fs::remove_file(aside.join(n));
    }
    if std::fs::remove_dir(aside).is_err() {
        let kept = sibling(target, "kept", 0);
        let dir = if std::fs::rename(aside, &kept).is_ok() { kept } else { aside.to_path_buf() };
        let left = entries(&dir).unwrap_or_default();
        return Err(Error::ForeignFiles { dir, files: shorten(left) });
    }
    Ok(())
}

/// Temporary directories beside `target` left by processes that no longer run (killed by
/// SIGKILL): a half-built set is removed; a previous set moved aside comes back where the
/// target is missing.
fn remove_stale(target: &Path) {
    let (Some(parent), Some(name)) = (target.parent(), target.file_name()) else { return };
    if !Path::new("/proc/self").exists() {
        return;
    }
    let prefix = format!(".{}.shadelab-", name.to_string_lossy());
    let Ok(list) = std::fs::read_dir(parent) else { return };
    for e in list.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = file.strip_prefix(&prefix) else { continue };
        let mut parts = rest.split('.');
        let (Some(what), Some(pid)) = (parts.next(), parts.next().and_then(|p| p.parse::<u32>().ok())) else { continue };
        if pid == std::process::id() || Path::new("/proc").join(pid.to_string()).exists() {
            continue;
        }
        match what {
            "old" if !target.exists() => {
                let _ = std::fs::rename(e.path(), target);
            }
            "new" | "del" | "old" => {
                let _ = std::fs::remove_dir_all(e.path());
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        entries(dir).unwrap()
    }

    fn set_of(target: &Path, files: &[&str]) -> Result<()> {
        let set = OutputSet::begin(target, &Inputs::new("test"), &files.iter().map(|f| f.to_string()).collect::<Vec<_>>())?;
        for f in files {
            std::fs::write(set.dir().join(f), f.as_bytes()).unwrap();
        }
        set.commit()
    }

    /// Both ways of swapping: a set replaces its predecessor whole (its own files only), a
    /// dropped set leaves the predecessor and no temporary, a foreign file is refused.
    #[test]
    fn sets_replace_sets_and_nothing_else() {
        let _serial = BUILDING_TESTS.lock().unwrap_or_else(|p| p.into_inner());
        for two in [false, true] {
            TWO_RENAMES.store(two, Ordering::Relaxed);
            let root = std::env::temp_dir().join(format!("shadelab-set-{}-{two}", std::process::id()));
            let _ = std::fs::remove_dir_all(&root);
            let target = root.join("out");
            set_of(&target, &["a", "b", "c"]).unwrap();
            assert_eq!(names(&target), [MANIFEST, "a", "b", "c"]);
            set_of(&target, &["a", "d"]).unwrap();
            assert_eq!(names(&target), [MANIFEST, "a", "d"]);
            let set = OutputSet::begin(&target, &Inputs::new("test"), &[]).unwrap();
            std::fs::write(set.dir().join("a"), b"new a").unwrap();
            set.keep_previous().unwrap();
            set.commit().unwrap();
            assert_eq!(
                (std::fs::read(target.join("a")).unwrap(), std::fs::read(target.join("d")).unwrap()),
                (b"new a".to_vec(), b"d".to_vec())
            );
            assert_eq!(names(&root), ["out"], "no temporary beside it");
            {
                let set = OutputSet::begin(&target, &Inputs::new("test"), &[]).unwrap();
                std::fs::write(set.dir().join("e"), b"e").unwrap();
            } // dropped: an error on the way
            assert_eq!(names(&target), [MANIFEST, "a", "d"]);
            assert_eq!(names(&root), ["out"]);
            std::fs::write(target.join("notes"), b"mine").unwrap();
            let e = set_of(&target, &["a"]).unwrap_err().to_string();
            assert!(e.contains("notes") && e.contains("refusing to replace"), "{e}");
            assert_eq!(std::fs::read(target.join("notes")).unwrap(), b"mine");
            // A directory from before manifests: replaced where the new set writes its names.
            let legacy = root.join("legacy");
            std::fs::create_dir_all(&legacy).unwrap();
            std::fs::write(legacy.join("a"), b"old").unwrap();
            set_of(&legacy, &["a", "b"]).unwrap();
            assert_eq!(std::fs::read(legacy.join("a")).unwrap(), b"a");
            std::fs::remove_dir_all(&root).unwrap();
        }
        TWO_RENAMES.store(false, Ordering::Relaxed);
    }

    /// A half-built set of a process that no longer runs is removed; a previous set it had
    /// moved aside comes back.
    #[test]
    fn stale_sets_of_dead_processes_are_cleaned_up() {
        let _serial = BUILDING_TESTS.lock().unwrap_or_else(|p| p.into_inner());
        let root = std::env::temp_dir().join(format!("shadelab-set-stale-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(&root).unwrap();
        let mut child = std::process::Command::new("true").spawn().unwrap();
        child.wait().unwrap();
        let dead = child.id();
        std::fs::create_dir_all(root.join(format!(".out.shadelab-new.{dead}.0"))).unwrap();
        let aside = root.join(format!(".out.shadelab-old.{dead}.0"));
        std::fs::create_dir_all(&aside).unwrap();
        std::fs::write(aside.join("a"), b"previous").unwrap();
        std::fs::write(aside.join(MANIFEST), format!("{MANIFEST_HEADER}\na\n")).unwrap();
        let target = root.join("out");
        let set = OutputSet::begin(&target, &Inputs::new("test"), &[]).unwrap();
        assert_eq!(std::fs::read(target.join("a")).unwrap(), b"previous", "the previous set is back");
        drop(set);
        assert_eq!(names(&root), ["out"]);
        std::fs::remove_dir_all(&root).unwrap();
    }

    /// The tests above switch a process-wide mode: one at a time.
    static BUILDING_TESTS: Mutex<()> = Mutex::new(());
}
