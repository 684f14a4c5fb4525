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

impl Mesh {
    pub fn load(path: &Path) -> Result<Mesh> {
        let err = |message: String| Error::Mesh { file: path.to_path_buf(), message };
        let bytes = crate::fsutil::read_input(path, MAX_MESH_BYTES).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => err("mesh file not found".into()),
            _ => err(e.to_string()),
        })?;
        Mesh::parse(&bytes, path)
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
                return Err(err(format!("object \"{}\": positions are not triples", model.name)));
            }
            for (i, p) in m.positions.chunks_exact(3).enumerate() {
                let v = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
                if !v.is_finite() || v.abs().max_element() > crate::scene::MAX_COORDINATE {
                    return Err(err(format!(
                        "object \"{}\": vertex {}: coordinates must be within +-1e6 (squared distances must stay finite in f32), got [{}, {}, {}]{}",
                        model.name,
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
                return Err(err(format!("object \"{}\": face indices are not a triangle list", model.name)));
            }
            for (t, tri) in m.indices.chunks_exact(3).enumerate() {
                if let Some(&bad) = tri.iter().find(|&&i| i as usize >= nv) {
                    return Err(err(format!(
                        "object \"{}\": triangle {} references vertex {} but the object has {nv} vertices",
                        model.name,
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
                if values.len() < need || !values.iter().all(|w| number(w)) {
                    return here(format!("`{kind}` needs {need} or more numbers, got \"{}\"", values.join(" ")));
                }
                match kind {
                    "v" => vertices += 1,
                    "vn" => normals += 1,
                    _ => uvs += 1,
                }
            }
            Some("f") => {
                for w in words {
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
                            return here(format!("face entry \"{w}\" is not an index"));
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
