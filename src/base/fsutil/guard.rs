//! Outputs checked against inputs by identity (device and inode, after links), so that no
//! command writes over a file it reads: a scene, a mesh, a `.brdf` file, a compared image. Names
//! are not enough: a symlink, `..`, a hard link or a bind mount give one file many names.
use crate::{Error, Result};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// A file's identity: device and inode of what the path resolves to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FileId {
    dev: u64,
    ino: u64,
}

/// The identity of what `path` names after links; None where it does not exist (yet).
pub fn file_id(path: &Path) -> Option<FileId> {
    std::fs::metadata(path).ok().map(|m| FileId { dev: m.dev(), ino: m.ino() })
}

/// The inputs of one command, each with its identity, to check its outputs against.
#[derive(Clone, Debug)]
pub struct Inputs {
    command: &'static str,
    files: Vec<(PathBuf, FileId)>,
}

impl Inputs {
    /// No inputs yet, for the command named `command` (in messages).
    pub fn new(command: &'static str) -> Inputs {
        Inputs { command, files: Vec::new() }
    }

    /// Adds an input (one that does not exist is left out: it fails where it is read, and
    /// nothing can be written over it).
    pub fn add(&mut self, path: &Path) {
        if let Some(id) = file_id(path) {
            if !self.files.iter().any(|(_, i)| *i == id) {
                self.files.push((path.to_path_buf(), id));
            }
        }
    }

    /// The input `output` names, if any (`-` and files that do not exist name none).
    fn clash(&self, output: &Path) -> Option<&Path> {
        if output.as_os_str() == "-" {
            return None;
        }
        let id = file_id(output)?;
        self.files.iter().find(|(_, i)| *i == id).map(|(p, _)| p.as_path())
    }

    fn refusal(&self, output: &Path, input: &Path) -> Error {
        Error::OutputIsInput { output: output.to_path_buf(), input: input.to_path_buf(), command: self.command }
    }

    /// Refuses a file output that is one of the inputs.
    pub fn check_file(&self, output: &Path) -> Result<()> {
        match self.clash(output) {
            Some(input) => Err(self.refusal(output, input)),
            None => Ok(()),
        }
    }

    /// Refuses a directory output where one of the files the command writes into it (`names`)
    /// is an input.
    pub fn check_names(&self, dir: &Path, names: &[&str]) -> Result<()> {
        names.iter().try_for_each(|n| self.check_file(&dir.join(n)))
    }

    /// Refuses a directory output that holds an input anywhere beneath it (an output set
    /// replaces the whole directory). Links inside are followed to files, not into directories.
    pub fn check_tree(&self, dir: &Path) -> Result<()> {
        let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
        let mut entries: Vec<_> = entries.flatten().collect();
        entries.sort_by_key(|e| e.file_name()); // the same refusal every time
        for e in entries {
            let path = e.path();
            self.check_file(&path)?;
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                self.check_tree(&path)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_of_every_kind_are_the_same_file_and_a_copy_is_not() {
        let dir = std::env::temp_dir().join(format!("shadelab-guard-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let input = dir.join("m.mesh");
        std::fs::write(&input, b"mesh").unwrap();
        std::fs::hard_link(&input, dir.join("hard.exr")).unwrap();
        std::os::unix::fs::symlink(&input, dir.join("sub/soft.png")).unwrap();
        std::fs::write(dir.join("copy.mesh"), b"mesh").unwrap();
        let mut inputs = Inputs::new("test");
        inputs.add(&input);
        inputs.add(&dir.join("missing.toml"));
        assert!(inputs.check_file(&dir.join("hard.exr")).is_err(), "a hard link");
        assert!(inputs.check_file(&dir.join("sub/soft.png")).is_err(), "a symlink");
        assert!(inputs.check_file(&dir.join("sub/../m.mesh")).is_err(), "..");
        assert!(inputs.check_file(&dir.join("copy.mesh")).is_ok(), "a copy is another file");
        assert!(inputs.check_file(&dir.join("new.png")).is_ok() && inputs.check_file(Path::new("-")).is_ok());
        assert!(inputs.check_names(&dir, &["a.png", "hard.exr"]).is_err());
        let e = inputs.check_tree(&dir.join("sub")).unwrap_err().to_string();
        assert!(e.contains("soft.png") && e.contains("m.mesh") && e.contains("is an input of this test"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
