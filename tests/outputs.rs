//! Output files the Unix way, on temporary files only: a regular file is replaced atomically
//! (no temporary left), `-o -` writes to stdout, an existing symlink is followed (its target
//! replaced, the link kept, a dangling one's target created), a FIFO is written through and
//! stays a FIFO, a directory is refused.
mod common;
use common::*;
use std::os::unix::fs::FileTypeExt;
use std::path::Path;

const PNG: &[u8] = b"\x89PNG\r\n\x1a\n";

fn scene() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/lambert.toml").to_str().unwrap().to_string()
}

fn render(out: &Path) -> (i32, Vec<u8>, String) {
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["render", &scene(), "--device", "cpu", "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    (run.status.code().unwrap_or(-1), run.stdout, String::from_utf8_lossy(&run.stderr).into_owned())
}

#[test]
fn a_regular_file_is_replaced_and_no_temporary_stays() {
    let dir = scratch_dir("out-regular");
    let out = dir.join("a.png");
    std::fs::write(&out, b"old").unwrap();
    let (code, _, err) = render(&out);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read(&out).unwrap().starts_with(PNG));
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
}

#[test]
fn dash_writes_to_stdout() {
    let (code, stdout, err) = render(Path::new("-"));
    assert_eq!(code, 0, "{err}");
    assert!(stdout.starts_with(PNG) && stdout.len() > 1000, "{} bytes", stdout.len());
    assert!(!Path::new("-").exists(), "no file named -");
}

#[test]
fn a_symlink_is_followed_and_kept() {
    let dir = scratch_dir("out-symlink");
    let target = dir.join("target.png");
    std::fs::write(&target, b"old").unwrap();
    let link = dir.join("link.png");
    std::os::unix::fs::symlink("target.png", &link).unwrap();
    let (code, _, err) = render(&link);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link stays a link");
    assert!(std::fs::read(&target).unwrap().starts_with(PNG), "its target is replaced");
    // A dangling link: its target is created.
    let dangling = dir.join("dangling.png");
    std::os::unix::fs::symlink("made.png", &dangling).unwrap();
    let (code, _, err) = render(&dangling);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::symlink_metadata(&dangling).unwrap().file_type().is_symlink());
    assert!(std::fs::read(dir.join("made.png")).unwrap().starts_with(PNG));
    assert!(temporaries(&dir).is_empty());
}

#[test]
fn a_fifo_is_written_through_and_stays_a_fifo() {
    let dir = scratch_dir("out-fifo");
    let fifo = dir.join("pipe");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(&fifo).unwrap())
    };
    let (code, _, err) = render(&fifo);
    assert_eq!(code, 0, "{err}");
    let got = reader.join().unwrap();
    assert!(got.starts_with(PNG) && got.len() > 1000, "{} bytes through the FIFO", got.len());
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO is not replaced");
}

#[test]
fn a_directory_is_refused() {
    let dir = scratch_dir("out-dir");
    let sub = dir.join("x.png");
    std::fs::create_dir_all(&sub).unwrap();
    let (code, _, err) = render(&sub);
    assert_eq!(code, 1);
    assert!(err.contains("is a directory"), "{err}");
}

/// The chunk types of a PNG file, in order.
fn chunks(png: &[u8]) -> Vec<(String, Vec<u8>)> {
    assert!(png.starts_with(PNG));
    let mut v = Vec::new();
    let mut i = 8;
    while i + 8 <= png.len() {
        let n = u32::from_be_bytes(png[i..i + 4].try_into().unwrap()) as usize;
        let kind = String::from_utf8_lossy(&png[i + 4..i + 8]).into_owned();
        v.push((kind, png[i + 8..i + 8 + n].to_vec()));
        i += 12 + n;
    }
    v
}

fn render_args(args: &[&str]) -> (i32, String) {
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab")).args(args).output().unwrap();
    (run.status.code().unwrap_or(-1), String::from_utf8_lossy(&run.stderr).into_owned())
}

/// Exact convention: sRGB-encoded with an sRGB chunk by default, linear with gAMA 1.0 under
/// --linear; seed convention: the framework's untagged bytes, and either flag is an error.
#[test]
fn pngs_carry_the_chunk_of_their_encoding() {
    let dir = scratch_dir("out-chunks");
    let exact = scene();
    let names = |p: &Path| chunks(&std::fs::read(p).unwrap()).into_iter().map(|c| c.0).collect::<Vec<_>>();
    let srgb = dir.join("srgb.png");
    let (code, err) = render_args(&["render", &exact, "--device", "cpu", "-o", srgb.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(names(&srgb).contains(&"sRGB".to_string()), "{:?}", names(&srgb));
    let linear = dir.join("linear.png");
    let (code, err) = render_args(&["render", &exact, "--device", "cpu", "--linear", "-o", linear.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let c = chunks(&std::fs::read(&linear).unwrap());
    let gama = c.iter().find(|c| c.0 == "gAMA").expect("a gAMA chunk");
    assert_eq!(u32::from_be_bytes(gama.1[..4].try_into().unwrap()), 100_000, "gamma 1.0");
    assert!(!c.iter().any(|c| c.0 == "sRGB"));
    // The sRGB file is brighter where the linear one is dark: the curve was applied.
    let (a, b) = (image::open(&srgb).unwrap().to_rgb8(), image::open(&linear).unwrap().to_rgb8());
    let mid = a.pixels().zip(b.pixels()).find(|(_, l)| l[1] > 20 && l[1] < 200).expect("a mid-tone pixel");
    assert!(mid.0[1] > mid.1[1], "{:?} vs {:?}", mid.0, mid.1);
    if let Some(seed) = seed_dir() {
        let s = seed.join("scenes/lambert-renderer.toml");
        let out = dir.join("seed.png");
        let (code, err) = render_args(&["render", s.to_str().unwrap(), "--device", "cpu", "-o", out.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
        assert!(!names(&out).iter().any(|n| n == "sRGB" || n == "gAMA" || n == "iCCP"), "{:?}", names(&out));
        for flag in ["--srgb", "--linear"] {
            let (code, err) =
                render_args(&["render", s.to_str().unwrap(), "--device", "cpu", flag, "-o", dir.join("x.png").to_str().unwrap()]);
            assert_eq!(code, 1, "{flag} on a seed scene");
            assert!(err.contains("applies to the exact convention"), "{err}");
            assert!(!dir.join("x.png").exists());
        }
    }
}
