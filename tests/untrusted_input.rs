//! Input a user did not write: a hostile file or material name reaches no generated page as live
//! HTML, an error about a file that is not of the kind expected echoes none of its content,
//! and the parameter counts the shader can take are checked when the file is read.
mod common;
use common::*;
use std::path::Path;

const HOSTILE: &str = "<img src=x onerror=alert(1)>";

/// A BRDF Explorer file of one slider.
const BRDF: &str = "analytic\n::begin parameters\nfloat a 0 1 .5\n::end parameters\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(a); }\n::end shader\n";

/// A scene of one triangle whose material `material` holds `brdfs` (TOML entries, each a
/// `[[materials.NAME.brdfs]]` body); `mesh` as its object's mesh.
fn scene(material: &str, brdfs: &[String], mesh: &str) -> String {
    let name = toml::Value::String(material.into());
    let mut s = format!(
        "[image]\nwidth = 8\nheight = 8\n[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nup = [0, 1, 0]\n[[lights]]\nposition = [0, 0, 5]\ncolor = [1, 1, 1]\n[[objects]]\nmesh = {}\nmaterial = {name}\n[materials.{name}]\nshading = \"brdf\"\n",
        toml::Value::String(mesh.into())
    );
    for b in brdfs {
        s.push_str(&format!("[[materials.{name}.brdfs]]\n{b}\n"));
    }
    s
}

fn run_explore(file: &Path, out: &Path) -> String {
    let (code, _, err) = shadelab(&["explore", file.to_str().unwrap(), "-o", out.to_str().unwrap(), "--angles", "0", "-q"]);
    assert_eq!(code, 0, "{err}");
    std::fs::read_to_string(out.join("report.html")).unwrap()
}

#[test]
fn hostile_names_are_escaped_text_in_the_report() {
    let dir = scratch_dir("untrusted-html");
    let brdf = dir.join(format!("{HOSTILE}.brdf"));
    std::fs::write(&brdf, BRDF).unwrap();
    let page = run_explore(&brdf, &dir.join("a"));
    assert!(page.contains("&lt;img src=x onerror=alert(1)&gt;.brdf"), "the name is shown");
    assert!(!page.contains("<img src=x"), "a live tag in {page}");
    // A material name is anything TOML quotes: a tag, a javascript: link, an image of a file
    // elsewhere (which the page would embed).
    let name = format!("{HOSTILE}<script>alert(2)</script>[go](javascript:alert(3))![k](/etc/hostname)");
    let toml = dir.join("s.toml");
    std::fs::write(&toml, scene(&name, &["model = \"lambert\"\nalbedo = [0.5, 0.5, 0.5]".into()], "tri.obj")).unwrap();
    let page = run_explore(&toml, &dir.join("b"));
    assert!(page.contains("&lt;script&gt;alert(2)&lt;/script&gt;"), "the name is shown");
    for live in ["<img src=x", "<script", "href=\"javascript", "src=\"/etc"] {
        assert!(!page.contains(live), "{live} in the page");
    }
}

/// Files that are not what a scene's `file =` or `mesh =` expects, each holding "s3cr3t".
const SECRETS: [(&str, &[u8]); 4] = [
    ("shadow", b"root:$6$s3cr3t.hash:19000:0:99999:7:::\ndaemon:*:19000:0:99999:7:::\n"),
    ("environ", b"API_KEY=s3cr3t-token\0HOME=/root\0"),
    ("vertex", b"v s3cr3t 1 2\nv 1 2 3\nf 1 2 3\n"),
    ("face", b"v 1 2 3\nv 1 2 4\nv 0 1 5\nf s3cr3t 2 3\n"),
];

#[test]
fn errors_echo_nothing_of_a_file_of_another_kind() {
    let dir = scratch_dir("untrusted-echo");
    std::fs::write(dir.join("tri.obj"), "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let lambert = "model = \"lambert\"\nalbedo = [0.5, 0.5, 0.5]".to_string();
    for (name, bytes) in SECRETS {
        std::fs::write(dir.join(name), bytes).unwrap();
        // As a BRDF Explorer file: the scene's parse fails on its first line.
        let explorer = scene("m", &[format!("model = \"explorer\"\nfile = \"{name}\"")], "tri.obj");
        let as_brdf = dir.join(format!("{name}-brdf.toml"));
        std::fs::write(&as_brdf, explorer).unwrap();
        // As a mesh: the render fails reading it.
        let as_mesh = dir.join(format!("{name}-mesh.toml"));
        std::fs::write(&as_mesh, scene("m", std::slice::from_ref(&lambert), name)).unwrap();
        for toml in [&as_brdf, &as_mesh] {
            let out = dir.join("out.png");
            let (code, _, err) = shadelab(&["render", toml.to_str().unwrap(), "--device", "cpu", "-o", out.to_str().unwrap()]);
            assert_eq!(code, 1, "{err}");
            assert!(err.contains(&format!("untrusted-echo/{name}")), "the file is named: {err}");
            assert!(!err.contains("s3cr3t"), "{name} echoed: {err}");
        }
        // As an image for compare.
        let path = dir.join(name);
        let (code, _, err) = shadelab(&["compare", path.to_str().unwrap(), path.to_str().unwrap()]);
        assert_eq!(code, 4, "{err}");
        assert!(!err.contains("s3cr3t"), "{name} echoed: {err}");
    }
}

/// A `.brdf` file of `floats` sliders p0, p1, ... summed by its shader.
fn brdf_of(floats: usize) -> String {
    let params: String = (0..floats).map(|k| format!("float p{k} 0 1 0.5\n")).collect();
    let sum: Vec<String> = (0..floats.min(4)).map(|k| format!("p{k}")).collect();
    format!("analytic\n::begin parameters\n{params}::end parameters\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) {{ return vec3({}); }}\n::end shader\n", sum.join(" + "))
}

#[test]
fn parameter_counts_past_the_shaders_limit_are_refused_when_read() {
    use shadelab::models::limits::{MAX_FILE_PARAMS, MAX_SCENE_BRDF_VALUES};
    let dir = scratch_dir("untrusted-limits");
    // One file of too many sliders (the had 5,000): refused at the first one too many,
    // parameter k sitting on line k + 2.
    std::fs::write(dir.join("wide.brdf"), brdf_of(5000)).unwrap();
    let text = scene("m", &["model = \"explorer\"\nfile = \"wide.brdf\"".into()], "tri.obj");
    let e = shadelab::scene::Scene::parse(&text, &dir.join("s.toml")).unwrap_err().to_string();
    let at = format!("wide.brdf:{}:1: more than {MAX_FILE_PARAMS} parameters", MAX_FILE_PARAMS + 3);
    assert!(e.contains(&at), "{e}");
    assert!(!e.contains("specialization-constant id"), "{e}");
    // The largest file allowed parses.
    std::fs::write(dir.join("widest.brdf"), brdf_of(MAX_FILE_PARAMS)).unwrap();
    let text = scene("m", &["model = \"explorer\"\nfile = \"widest.brdf\"".into()], "tri.obj");
    assert!(shadelab::scene::Scene::parse(&text, &dir.join("s.toml")).is_ok());
    // Many files in one material: 6 values each, so entry n (from 0) brings the count to
    // 6 (n + 1), past the limit at n = limit / 6; the error names that entry and its line.
    std::fs::write(dir.join("six.brdf"), brdf_of(6)).unwrap();
    let entries = vec!["model = \"explorer\"\nfile = \"six.brdf\"".to_string(); 200];
    let text = scene("m", &entries, "tri.obj");
    let e = shadelab::scene::Scene::parse(&text, &dir.join("s.toml")).unwrap_err().to_string();
    let n = MAX_SCENE_BRDF_VALUES / 6;
    // The line of the entry's [[...]] header.
    let line = text.match_indices("[[materials").nth(n).map(|(i, _)| text[..i].lines().count() + 1).unwrap();
    let at = format!(
        "s.toml:{line}:1: materials.m.brdfs[{n}]: the scene's BRDF parameters pass {MAX_SCENE_BRDF_VALUES} values here ({} with this entry",
        6 * (n + 1)
    );
    assert!(e.contains(&at), "{e}\nexpected {at}");
    // One entry fewer is within the limit.
    let text = scene("m", &entries[..n], "tri.obj");
    assert!(shadelab::scene::Scene::parse(&text, &dir.join("s.toml")).is_ok());
}
