//! Large allocations that fail with an error instead of aborting the process: a 16384x16384
//! frame asks for gigabytes, and a machine with less says so by name.
use bytemuck::Zeroable;

/// A zeroed vector of `n` items (lazily zeroed pages, like `bytemuck::zeroed_vec`), or None
/// when the memory cannot be had.
pub fn try_zeroed_vec<T: Zeroable>(n: usize) -> Option<Vec<T>> {
    if n == 0 || std::mem::size_of::<T>() == 0 {
        return Some(bytemuck::zeroed_vec(n));
    }
    let layout = std::alloc::Layout::array::<T>(n).ok()?;
    // SAFETY: the layout has a non-zero size; a null pointer is handled; T is Zeroable, so all
    // zero bytes are a valid T, and the Vec takes ownership with the allocation's layout.
    unsafe {
        let ptr = std::alloc::alloc_zeroed(layout) as *mut T;
        (!ptr.is_null()).then(|| Vec::from_raw_parts(ptr, n, n))
    }
}

/// `try_zeroed_vec`, or the library's out-of-memory error naming `what`.
pub fn zeroed_or_error<T: Zeroable>(n: usize, what: &str) -> crate::Result<Vec<T>> {
    try_zeroed_vec(n).ok_or_else(|| crate::Error::OutOfMemory { what: what.to_string(), bytes: n.saturating_mul(std::mem::size_of::<T>()) })
}
