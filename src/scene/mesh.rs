//! OBJ meshes through tobj: triangulated, single-indexed, validated, with normals guaranteed.
use crate::error::{Error, Result};
use glam::DVec3;
use std::path::Path;

#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub positions: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// The largest OBJ file read (1 GiB, about 20 M triangles).
pub const MAX_MESH_BYTES: u64 = 1 << 30;

/// Files below this size are parsed as fast as a kept parse is read back.
const MIN_KEPT_BYTES: usize = 64 << 10;

/// A parse is kept only where it takes at most an eighth of the cache's cap: a huge mesh
/// would write hundreds of megabytes and push everything else out of the cache.
fn worth_keeping(entry_bytes: usize, cap: u64) -> bool {
    entry_bytes as u64 <= cap / 8
}

/// First bytes of a kept parse (the cache's entry layout), and the parser's version: bump when
/// `parse` changes what it makes of a file.
const MESH_MAGIC: &[u8; 16] = b"shadelab-msh v1\n";
const PARSE_TAG: &str = concat!("shadelab ", env!("CARGO_PKG_VERSION"), ", tobj 4 triangulated single-indexed, normals guaranteed, v1");

impl Mesh {
    pub fn load(path: &Path) -> Result<Mesh> {
        Self::load_kept(path, None)
    }

    /// `load`, with the parse of a larger file kept in `cache` (crate::base::cache's directory) by
    /// the sha256 of its bytes: tobj takes 3-5 ms over the 9,120-triangle teapot, reading its
    /// kept parse back about 1 ms. A damaged entry is parsed afresh.
    pub fn load_kept(path: &Path, cache: Option<&Path>) -> Result<Mesh> {
        let err = |message: String| Error::Mesh { file: path.to_path_buf(), message };
        let bytes = crate::base::fsutil::read_input(path, MAX_MESH_BYTES).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => err("mesh file not found".into()),
            _ => err(e.to_string()),
        })?;
        // A file too large to be kept is not even hashed.
        let keepable = bytes.len() >= MIN_KEPT_BYTES && worth_keeping(bytes.len(), crate::base::cache::cache_cap_bytes());
        let Some(dir) = cache.filter(|_| keepable) else { return Mesh::parse(&bytes, path) };
        let key = crate::base::cache::key_of(&[PARSE_TAG.as_bytes(), &bytes]);
        let file = dir.join(format!("{key}.mesh"));
        if let Some(mesh) = crate::base::cache::read(&file, MESH_MAGIC, &key).and_then(|b| Mesh::decode(&b)) {
            return Ok(mesh);
        }
        let mesh = Mesh::parse(&bytes, path)?;
        let payload = mesh.encode();
        if worth_keeping(payload.len(), crate::base::cache::cache_cap_bytes()) {
            crate::base::cache::store(&file, MESH_MAGIC, &key, &payload);
        }
        Ok(mesh)
    }

    /// Vertex and triangle counts, then positions, normals and triangles as little-endian
    /// arrays.
    fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(16 + self.positions.len() * 48 + self.triangles.len() * 12);
        out.extend((self.positions.len() as u64).to_le_bytes());
        out.extend((self.triangles.len() as u64).to_le_bytes());
        for v in self.positions.iter().chain(&self.normals) {
            v.to_array().iter().for_each(|c| out.extend(c.to_le_bytes()));
        }
        self.triangles.iter().flatten().for_each(|i| out.extend(i.to_le_bytes()));
        out
    }

    /// `encode`'s bytes back; None unless they are exactly a mesh whose indices are in range.
    fn decode(b: &[u8]) -> Option<Mesh> {
        let count = |at: usize| Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?) as usize);
        let (nv, nt) = (count(0)?, count(8)?);
        if b.len() != 16usize.checked_add(nv.checked_mul(48)?)?.checked_add(nt.checked_mul(12)?)? {
            return None;
        }
        let f64_at = |c: &[u8], k: usize| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().unwrap());
        let u32_at = |c: &[u8], k: usize| u32::from_le_bytes(c[4 * k..4 * k + 4].try_into().unwrap());
        let vecs = |at: usize| b[at..at + nv * 24].chunks_exact(24).map(|c| DVec3::new(f64_at(c, 0), f64_at(c, 1), f64_at(c, 2))).collect();
        let (positions, normals) = (vecs(16), vecs(16 + nv * 24));
        let triangles: Vec<[u32; 3]> = b[16 + nv * 48..].chunks_exact(12).map(|c| [u32_at(c, 0), u32_at(c, 1), u32_at(c, 2)]).collect();
        (triangles.iter().flatten().all(|&i| (i as usize) < nv) && !triangles.is_empty()).then_some(Mesh { positions, normals, triangles })
    }

    /// Parses OBJ bytes (`path` names the file in messages).
    pub fn parse(bytes: &[u8], path: &Path) -> Result<Mesh> {
        let err = |message: String| Error::Mesh { file: path.to_path_buf(), message };
        let opts = tobj::LoadOptions { triangulate: true, single_index: true, ignore_points: true, ignore_lines: true };
        // Material libraries are never opened: shading does not use OBJ materials (the seed
        // teapot names a Teapot.mtl that does not exist, and a `mtllib` could name a FIFO).
        let no_materials = |_: &Path| Err(tobj::LoadError::OpenFileFailed);
        if let Err(e) = std::str::from_utf8(bytes) {
            let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
            return Err(err(format!("line {line}: not UTF-8 text (byte {})", e.valid_up_to())));
        }
        let (models, _materials) = tobj::load_obj_buf(&mut &bytes[..], &opts, no_materials).map_err(|e| {
            let at = std::str::from_utf8(bytes).ok().and_then(locate_bad_face);
            match at {
                Some((line, msg)) => err(format!("line {line}: {msg}")),
                None => err(format!("not a readable OBJ file: {e}")),
            }
        })?;
        let mut mesh = Mesh::default();
        let mut missing_normals = false;
        for model in &models {
            let m = &model.mesh;
            let base = mesh.positions.len();
            let nv = m.positions.len() / 3;
            if m.positions.len() % 3 != 0 {
                return Err(err(format!("{}: positions are not triples", object(&model.name))));
            }
            for (i, p) in m.positions.chunks_exact(3).enumerate() {
                let v = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
                if !v.is_finite() || v.abs().max_element() > crate::scene::MAX_COORDINATE {
                    return Err(err(format!(
                        "{}: vertex {}: coordinates must be within +-1e6 (squared distances must stay finite in f32), got [{}, {}, {}]{}",
                        object(&model.name),
                        i + 1,
                        p[0],
                        p[1],
                        p[2],
                        if v.is_finite() { "" } else { " (beyond f32's range as written)" }
                    )));
                }
                mesh.positions.push(v);
            }
            if m.normals.len() == m.positions.len() {
                mesh.normals.extend(m.normals.chunks_exact(3).map(|n| DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64)));
            } else {
                missing_normals = true;
                mesh.normals.extend(std::iter::repeat_n(DVec3::ZERO, nv));
            }
            if m.indices.len() % 3 != 0 {
                return Err(err(format!("{}: face indices are not a triangle list", object(&model.name))));
            }
            for (t, tri) in m.indices.chunks_exact(3).enumerate() {
                if let Some(&bad) = tri.iter().find(|&&i| i as usize >= nv) {
                    return Err(err(format!(
                        "{}: triangle {} references vertex {} but the object has {nv} vertices",
                        object(&model.name),
                        t + 1,
                        bad as i64 + 1
                    )));
                }
                mesh.triangles.push([tri[0] + base as u32, tri[1] + base as u32, tri[2] + base as u32]);
            }
        }
        if mesh.triangles.is_empty() {
            return Err(err("the mesh has no faces (empty mesh)".into()));
        }
        if missing_normals || mesh.normals.iter().any(|n| !n.is_finite()) {
            mesh.compute_normals();
        }
        Ok(mesh)
    }

    /// Area-weighted vertex normals: the unnormalized face cross product is the area weight.
    pub fn compute_normals(&mut self) {
        let mut acc = vec![DVec3::ZERO; self.positions.len()];
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            let n = (b - a).cross(c - a);
            for &i in t {
                acc[i as usize] += n;
            }
        }
        self.normals = acc.into_iter().map(|n| n.normalize_or_zero()).collect();
    }
}

/// An OBJ object in messages: `object "name"` where the name is a short word (letters,
/// digits, `_ - .`), else just `an object`: the text could be any file's line.
fn object(name: &str) -> String {
    let word = !name.is_empty() && name.len() <= 32 && name.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
    if word {
        format!("object \"{name}\"")
    } else {
        "an object".into()
    }
}

/// tobj reports a bad face index without its line: find the first face that references a
/// vertex not defined before it (OBJ indices are 1-based, negative ones count back).
fn locate_bad_face(text: &str) -> Option<(usize, String)> {
    let (mut vertices, mut normals, mut uvs) = (0i64, 0i64, 0i64);
    let number = |w: &str| w.parse::<f32>().is_ok();
    for (no, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let here = |msg: String| Some((no + 1, msg));
        match words.next() {
            Some(kind @ ("v" | "vn" | "vt")) => {
                let values: Vec<&str> = words.collect();
                let need = if kind == "vt" { 1 } else { 3 };
                // (Which field, not its text: the file may not be an OBJ at all.)
                if let Some(k) = values.iter().position(|w| !number(w)) {
                    return here(format!("`{kind}` needs {need} or more numbers, and field {} is not a number", k + 1));
                }
                if values.len() < need {
                    return here(format!("`{kind}` needs {need} or more numbers, got {}", values.len()));
                }
                match kind {
                    "v" => vertices += 1,
                    "vn" => normals += 1,
                    _ => uvs += 1,
                }
            }
            Some("f") => {
                for (entry, w) in words.enumerate() {
                    let mut parts = w.split('/');
                    for (slot, (count, what, plural)) in [
                        (vertices, "vertex", "vertices"),
                        (uvs, "texture coordinate", "texture coordinates"),
                        (normals, "normal", "normals"),
                    ]
                    .into_iter()
                    .enumerate()
                    {
                        let Some(part) = parts.next() else { break };
                        if part.is_empty() && slot > 0 {
                            continue; // `1//2`: no texture coordinate
                        }
                        let Ok(idx) = part.parse::<i64>() else {
                            return here(format!("face entry {} is not an index", entry + 1));
                        };
                        let resolved = if idx < 0 { count + idx + 1 } else { idx };
                        if resolved < 1 || resolved > count {
                            return here(format!("face references {what} {idx}, but {count} {plural} are defined before it"));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(a: &Mesh, b: &Mesh) -> bool {
        a.positions == b.positions && a.normals == b.normals && a.triangles == b.triangles
    }

    #[test]
    fn kept_parses_are_the_parse_and_heal_when_damaged() {
        let dir = crate::vk::tests::TempDir::new("meshes");
        let teapot = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/teapot.obj");
        let parsed = Mesh::load(&teapot).unwrap();
        let entries = || std::fs::read_dir(&dir.0).unwrap().flatten().map(|e| e.path()).collect::<Vec<_>>();
        assert!(same(&Mesh::load_kept(&teapot, Some(&dir.0)).unwrap(), &parsed));
        let kept = entries();
        assert_eq!(kept.len(), 1, "the parse is kept");
        // Read back; then damaged (a flipped byte, a truncation): parsed afresh and rewritten.
        assert!(same(&Mesh::load_kept(&teapot, Some(&dir.0)).unwrap(), &parsed));
        let original = std::fs::read(&kept[0]).unwrap();
        for damage in [|b: &mut Vec<u8>| b[100] ^= 1, |b: &mut Vec<u8>| b.truncate(b.len() - 12)] {
            let mut bytes = original.clone();
            damage(&mut bytes);
            std::fs::write(&kept[0], &bytes).unwrap();
            assert!(same(&Mesh::load_kept(&teapot, Some(&dir.0)).unwrap(), &parsed));
            assert_eq!(std::fs::read(&kept[0]).unwrap(), original, "the damaged entry was rewritten");
        }
        // Other bytes are another entry; small files are parsed, never kept.
        let changed = dir.0.join("changed.obj");
        let text = std::fs::read_to_string(&teapot).unwrap().replacen("v 1.103154", "v 1.203154", 1);
        std::fs::write(&changed, &text).unwrap();
        let other = Mesh::load_kept(&changed, Some(&dir.0)).unwrap();
        assert_eq!(other.positions[0].x, 1.203154f32 as f64);
        assert_eq!(entries().iter().filter(|p| p.extension().is_some_and(|x| x == "mesh")).count(), 2);
        let small = dir.0.join("small.obj");
        std::fs::write(&small, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        Mesh::load_kept(&small, Some(&dir.0)).unwrap();
        assert_eq!(entries().iter().filter(|p| p.extension().is_some_and(|x| x == "mesh")).count(), 2);
    }

    #[test]
    fn only_parses_within_an_eighth_of_the_cap_are_kept() {
        assert!(worth_keeping(333_000, 64 << 20));
        assert!(worth_keeping(8 << 20, 64 << 20));
        assert!(!worth_keeping((8 << 20) + 1, 64 << 20));
        assert!(!worth_keeping(1, 0));
    }

    #[test]
    fn a_kept_parse_must_be_exactly_a_mesh() {
        let m = Mesh { positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y], normals: vec![DVec3::Z; 3], triangles: vec![[0, 1, 2]] };
        let bytes = m.encode();
        assert!(same(&Mesh::decode(&bytes).unwrap(), &m));
        assert!(Mesh::decode(&bytes[..bytes.len() - 1]).is_none(), "short");
        let mut out_of_range = bytes.clone();
        let n = out_of_range.len();
        out_of_range[n - 4..].copy_from_slice(&3u32.to_le_bytes());
        assert!(Mesh::decode(&out_of_range).is_none(), "an index past the vertices");
        let mut huge = bytes;
        huge[..8].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(Mesh::decode(&huge).is_none(), "counts that overflow");
    }

    #[test]
    fn area_weighted_normals_of_a_quad_point_up() {
        let mut m = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 0.0, -1.0), DVec3::NEG_Z],
            normals: vec![],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        };
        m.compute_normals();
        for n in &m.normals {
            assert!((*n - DVec3::Y).length() < 1e-12, "{n:?}");
        }
    }
}
