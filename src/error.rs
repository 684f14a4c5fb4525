//! The library's error type: every failure a user can cause names the file, the line and the key.
use std::path::PathBuf;

#[derive(thiserror::Error, Debug)]
pub enum Error {
    /// A scene or BRDF file that does not parse or does not validate.
    #[error("{}:{line}:{col}: {message}", file.display())]
    Scene { file: PathBuf, line: usize, col: usize, message: String },
    /// A `--set` that does not fit the file it is applied to.
    #[error("{}: {message}", file.display())]
    Setting { file: PathBuf, message: String },
    #[error("{}: {message}", file.display())]
    Mesh { file: PathBuf, message: String },
    /// (The cause is part of the message, not an error source: anyhow's chain would print it
    /// twice. thiserror takes a field named `source` as one, hence `cause`.)
    #[error("{}: {cause}", path.display())]
    Io { path: PathBuf, cause: std::io::Error },
    #[error("{}: {message}", path.display())]
    Image { path: PathBuf, message: String },
    /// `available`: what the process could still get when it was checked (alloc.rs), where
    /// known; None: an allocation of `bytes` failed.
    #[error("not enough memory: {:.2} GB needed for {what}, {}", *bytes as f64 / 1e9, crate::alloc::show_available(*available))]
    OutOfMemory { what: String, bytes: usize, available: Option<u64> },
    /// The CPU path of a scene whose model has no f64 twin.
    #[error("{}: {model} has no f64 CPU twin: render it on the device (--device gpu); its reference is the device's f64 result", scene.display())]
    NoCpuTwin { scene: PathBuf, model: String },
    /// An output that is one of the command's inputs (the same file, by identity), refused
    /// before any work.
    #[error("{}: is an input of this {command} ({}); refusing to overwrite it", output.display(), input.display())]
    OutputIsInput { output: PathBuf, input: PathBuf, command: &'static str },
    /// An output directory holding files its previous output set did not write (`fsutil::OutputSet`).
    #[error("{}: holds {} that no shadelab output set wrote ({}); refusing to replace the directory: name a new or empty one, or move {}", dir.display(), if files.len() == 1 { "a file" } else { "files" }, files.join(", "), if files.len() == 1 { "it" } else { "them" })]
    ForeignFiles { dir: PathBuf, files: Vec<String> },
    /// A product of counts the user controls past its limit (limits.rs), refused before any work.
    #[error("{what}: {count} {unit} ({how}) is more than the {limit} allowed")]
    TooMuchWork { what: String, count: u128, unit: String, how: String, limit: u64 },
    /// The GPU path of `render` given no scene.
    #[error("no scene to render")]
    NoScene,
    /// Device pixels that came out NaN or Inf for a scene inside the numeric contract (a bug):
    /// nothing was written.
    #[error("{}: {nonfinite} of {covered} pixels came out NaN or Inf at {precision}; nothing was written. The scene's values are inside the numeric contract, so this is a bug: please report the scene", scene.display())]
    NonFinitePixels { scene: PathBuf, nonfinite: usize, covered: usize, precision: &'static str },
    #[error(transparent)]
    Gpu(#[from] crate::vk::GpuError),
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Error::Io { path: path.into(), cause }
    }
}
