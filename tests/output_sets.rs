//! Output sets are all or nothing: sweep and explore build their directory beside the target
//! and swap it in at the end, so that SIGINT mid-run or an error mid-set leaves the previous
//! set byte for byte, and no temporary directory; a directory holding files that no set wrote
//! is refused before any work, those files untouched.
mod common;
use common::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

fn teapot() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/lambert.toml").to_str().unwrap().to_string()
}

/// Every file of a directory with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap()))
        .collect()
}

/// The temporary directories of sets for `out` beside it.
fn set_temporaries(out: &Path) -> Vec<PathBuf> {
    let prefix = format!(".{}.shadelab-", out.file_name().unwrap().to_str().unwrap());
    std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .map(|e| e.path())
        .collect()
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_shadelab")).args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap()
}

/// Waits until `ready` holds (polling; the run is long enough that it does before the end),
/// then sends SIGINT; returns the exit code and stderr.
fn interrupt_when(mut child: Child, ready: impl Fn() -> bool) -> (Option<i32>, String) {
    while !ready() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it could be interrupted");
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    // SAFETY: a process of ours, still running.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    let out = child.wait_with_output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// 40 steps of a 1000x1000 teapot, each rasterized anew.
fn long_sweep_args(out: &Path) -> Vec<String> {
    let widths: Vec<String> = (1000..1040).map(|w| w.to_string()).collect();
    ["sweep", &teapot(), "--set", &format!("image.width={}", widths.join(",")), "--set", "image.height=1000", "-o", out.to_str().unwrap()]
        .map(String::from)
        .to_vec()
}

fn old_sweep(out: &Path) -> BTreeMap<String, Vec<u8>> {
    let (code, _, err) = shadelab(&["sweep", &teapot(), "--set", "materials.teapot.albedo=0.2,0.5,0.9", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let old = snapshot(out);
    assert!(old.contains_key("02.png") && old.contains_key("sweep.json") && old.contains_key(".shadelab-set"), "{:?}", old.keys());
    old
}

#[test]
fn a_sweep_interrupted_mid_run_leaves_the_previous_set() {
    let dir = scratch_dir("set-sweep-sigint");
    let out = dir.join("out");
    let old = old_sweep(&out);
    let args = long_sweep_args(&out);
    let child = spawn(&args.iter().map(String::as_str).collect::<Vec<_>>());
    // Mid-run: the new set's first image is written.
    let (code, err) = interrupt_when(child, || set_temporaries(&out).iter().any(|t| t.join("00.png").exists()));
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert_eq!(snapshot(&out), old, "the previous set, byte for byte");
    assert_eq!(set_temporaries(&out), Vec::<PathBuf>::new());
}

#[test]
fn an_explore_interrupted_mid_run_leaves_the_previous_set() {
    let dir = scratch_dir("set-explore-sigint");
    let out = dir.join("views");
    let brdfs = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/brdfs");
    let ggx = brdfs.join("ggx.toml");
    let (code, _, err) = shadelab(&["explore", ggx.to_str().unwrap(), "--angles", "30", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let old = snapshot(&out);
    assert!(old.contains_key("explore.json") && old.contains_key("lobe-30-polar.png"), "{:?}", old.keys());
    let mut args: Vec<String> =
        ["explore", "--angles", "0,10,20,30,40,50,60,70,80", "-o", out.to_str().unwrap()].map(String::from).to_vec();
    args.extend(std::fs::read_dir(&brdfs).unwrap().flatten().map(|e| e.path().to_str().unwrap().to_string()));
    let child = spawn(&args.iter().map(String::as_str).collect::<Vec<_>>());
    // The views are computed before any file is written: interrupt once the set is begun.
    let (code, err) = interrupt_when(child, || !set_temporaries(&out).is_empty());
    assert_eq!(code, Some(130), "{err}");
    assert_eq!(snapshot(&out), old, "the previous set, byte for byte");
    assert_eq!(set_temporaries(&out), Vec::<PathBuf>::new());
}

/// A step that cannot be rendered (its mesh is missing) after the first was written.
#[test]
fn an_error_mid_set_leaves_the_previous_set() {
    let dir = scratch_dir("set-sweep-error");
    let out = dir.join("out");
    let old = old_sweep(&out);
    let (code, _, err) =
        shadelab(&["sweep", &teapot(), "--set", "objects.0.mesh=\"../teapot.obj\",\"../missing.obj\"", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("missing.obj"), "{err}");
    assert_eq!(snapshot(&out), old, "the previous set, byte for byte");
    assert_eq!(set_temporaries(&out), Vec::<PathBuf>::new());
}

/// A smaller set replaces a larger one whole; a file no set wrote is refused, kept, and named.
#[test]
fn a_set_replaces_its_predecessor_whole_and_nothing_else() {
    let dir = scratch_dir("set-replace");
    let out = dir.join("out");
    old_sweep(&out);
    let (code, _, err) = shadelab(&["sweep", &teapot(), "--set", "materials.teapot.albedo=0.3,0.6", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let names: Vec<String> = snapshot(&out).into_keys().collect();
    assert_eq!(names, [".shadelab-set", "00.png", "01.png", "sheet.png", "sweep.json"], "02.png of the previous set is gone");
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    let before = snapshot(&out);
    let (code, _, err) = shadelab(&["sweep", &teapot(), "--set", "materials.teapot.albedo=0.4,0.7", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("notes.txt") && err.contains("refusing to replace"), "{err}");
    assert_eq!(snapshot(&out), before);
    assert_eq!(set_temporaries(&out), Vec::<PathBuf>::new());
}
