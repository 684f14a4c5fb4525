//! Specialization constants: how a scene's constants and the workgroup size reach a compiled
//! shader without recompiling it.
use ash::vk;

/// Specialization constants: (constant_id, value) entries, each 4 or 8 bytes (32-bit integers
/// and floats, doubles).
#[derive(Clone, Debug, Default)]
pub struct Specialization {
    pub(super) entries: Vec<vk::SpecializationMapEntry>,
    pub(super) data: Vec<u8>,
}

impl Specialization {
    pub fn new() -> Specialization {
        Specialization::default()
    }
    fn push(mut self, id: u32, bytes: &[u8]) -> Specialization {
        self.entries.push(vk::SpecializationMapEntry { constant_id: id, offset: self.data.len() as u32, size: bytes.len() });
        self.data.extend_from_slice(bytes);
        self
    }
    pub fn u32(self, id: u32, v: u32) -> Specialization {
        self.push(id, &v.to_ne_bytes())
    }
    pub fn f32(self, id: u32, v: f32) -> Specialization {
        self.push(id, &v.to_ne_bytes())
    }
    pub fn f64(self, id: u32, v: f64) -> Specialization {
        self.push(id, &v.to_ne_bytes())
    }
    /// These entries followed by `other`'s.
    pub fn extend(mut self, other: &Specialization) -> Specialization {
        let base = self.data.len() as u32;
        self.entries.extend(other.entries.iter().map(|e| vk::SpecializationMapEntry { offset: e.offset + base, ..*e }));
        self.data.extend_from_slice(&other.data);
        self
    }
    pub fn len(&self) -> usize {
        self.entries.len()
    }
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
    pub(crate) fn parts(&self) -> (&[vk::SpecializationMapEntry], &[u8]) {
        (&self.entries, &self.data)
    }
}
