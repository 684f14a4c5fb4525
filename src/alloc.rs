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

/// Memory the process can still get, in bytes: the smaller of the kernel's MemAvailable and
/// the room left under an address-space limit (RLIMIT_AS); None where neither is known.
pub fn available_bytes() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        let line = t.lines().find(|l| l.starts_with("MemAvailable:"))?;
        line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kb| kb * 1024)
    });
    let room = address_space_room();
    match (meminfo, room) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

#[cfg(target_os = "linux")]
fn address_space_room() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits.lines().find(|l| l.starts_with("Max address space"))?;
    let soft = line.split_whitespace().nth(3)?;
    let limit: u64 = soft.parse().ok()?; // "unlimited" does not parse: no limit
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let used_kb: u64 = status.lines().find(|l| l.starts_with("VmSize:"))?.split_whitespace().nth(1)?.parse().ok()?;
    Some(limit.saturating_sub(used_kb * 1024))
}

#[cfg(not(target_os = "linux"))]
fn address_space_room() -> Option<u64> {
    None
}

/// Refuses, before any work, a frame whose fixed buffers alone (`bytes_per_pixel` for every
/// pixel) exceed the memory the process can get.
pub fn check_frame_fits(width: u32, height: u32, bytes_per_pixel: u64, what: &str) -> crate::Result<()> {
    let need = width as u64 * height as u64 * bytes_per_pixel;
    match available_bytes() {
        Some(have) if need > have => Err(crate::Error::OutOfMemory {
            what: format!(
                "{what} at {width}x{height} (about {:.2} GiB needed, {:.2} GiB available)",
                need as f64 / (1u64 << 30) as f64,
                have as f64 / (1u64 << 30) as f64
            ),
            bytes: need as usize,
        }),
        _ => Ok(()),
    }
}
