//! OBJ meshes: any bytes load to a validated mesh (finite, in-range indices, normals) or to an
//! error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(m) = shadelab::scene::mesh::Mesh::parse(data, std::path::Path::new("fuzz.obj")) {
        assert_eq!(m.positions.len(), m.normals.len());
        assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.positions.len()));
        assert!(m.positions.iter().all(|p| p.is_finite()));
    }
});
