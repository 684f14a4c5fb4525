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
    try_zeroed_vec(n).ok_or_else(|| out_of_memory(what, n.saturating_mul(std::mem::size_of::<T>())))
}

/// The error of a failed allocation of `bytes` for `what`.
pub fn out_of_memory(what: &str, bytes: usize) -> crate::Error {
    crate::Error::OutOfMemory { what: what.to_string(), bytes, available: None }
}

/// Refuses, before the work that needs them, `need` bytes for `what` where the process cannot
/// get them (`available_bytes`): an error instead of an abort half way, with nothing written.
pub fn fits(need: u64, what: impl FnOnce() -> String) -> crate::Result<()> {
    match available_bytes() {
        Some(have) if need > have => {
            Err(crate::Error::OutOfMemory { what: what(), bytes: usize::try_from(need).unwrap_or(usize::MAX), available: Some(have) })
        }
        _ => Ok(()),
    }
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
    fits(width as u64 * height as u64 * bytes_per_pixel, || format!("{what} at {width}x{height}"))
}

/// A zeroed, page-aligned array of plain-old-data items whose mapping is a whole number of
/// pages: the G-buffer's texels, so that a device can read them in place (host-memory import
/// wants exactly that) instead of a copy into fresh device memory that page-faults every page.
/// Like a large calloc, its pages arrive zeroed on first touch.
pub struct PageVec<T: bytemuck::Pod> {
    ptr: std::ptr::NonNull<T>,
    len: usize,
    /// The mapping's length: `len` items rounded up to whole pages (0 when empty).
    bytes: usize,
}

// SAFETY: a PageVec owns its memory exclusively, like a Vec.
unsafe impl<T: bytemuck::Pod + Send> Send for PageVec<T> {}
unsafe impl<T: bytemuck::Pod + Sync> Sync for PageVec<T> {}

const PAGE: usize = 4096;

impl<T: bytemuck::Pod> PageVec<T> {
    /// `n` zeroed items, or None when the memory cannot be had.
    pub fn try_zeroed(n: usize) -> Option<PageVec<T>> {
        let (mut v, fresh) = Self::try_any(n)?;
        if !fresh {
            // SAFETY: a recycled mapping, `bytes` long and ours alone.
            let all = unsafe { std::slice::from_raw_parts_mut(v.ptr.as_ptr().cast::<u8>(), v.bytes) };
            use rayon::prelude::*;
            all.par_chunks_mut(1 << 20).for_each(|c| c.fill(0));
        }
        v.len = n;
        Some(v)
    }

    /// `n` items of unspecified (but valid: T is Pod) contents, for a producer that writes
    /// every item: a recycled mapping of the same size where one is spare, whose pages are
    /// already faulted in (a fresh frame's texels fault about 3,300 pages at 1080p), else
    /// fresh zeroed pages.
    pub fn try_for_overwrite(n: usize) -> Option<PageVec<T>> {
        Self::try_any(n).map(|(v, _)| v)
    }

    /// The mapping for `n` items and whether it is fresh (zeroed, not yet faulted in).
    fn try_any(n: usize) -> Option<(PageVec<T>, bool)> {
        let size = n.checked_mul(std::mem::size_of::<T>())?;
        if size == 0 {
            return Some((PageVec { ptr: std::ptr::NonNull::dangling(), len: n, bytes: 0 }, true));
        }
        let bytes = size.checked_next_multiple_of(PAGE)?;
        if let Some(ptr) = spare::take(bytes) {
            return Some((PageVec { ptr: ptr.cast(), len: n, bytes }, false));
        }
        let ptr = map_zeroed(bytes)?;
        Some((PageVec { ptr: ptr.cast(), len: n, bytes }, true))
    }

    /// `try_for_overwrite`, or the library's out-of-memory error naming `what`.
    pub fn for_overwrite_or_error(n: usize, what: &str) -> crate::Result<PageVec<T>> {
        Self::try_for_overwrite(n).ok_or_else(|| out_of_memory(what, n.saturating_mul(std::mem::size_of::<T>())))
    }

    /// A copy of `items`.
    pub fn from_slice(items: &[T]) -> PageVec<T> {
        let mut v = Self::try_zeroed(items.len()).unwrap_or_else(|| panic!("out of memory for {} items", items.len()));
        v.copy_from_slice(items);
        v
    }

    /// `try_for_overwrite` with every page faulted in now (both cores), so that whoever writes
    /// the items later takes no page faults: a render does this beside the device's start-up,
    /// off its critical path.
    pub fn try_prefaulted(n: usize) -> Option<PageVec<T>> {
        let (v, fresh) = Self::try_any(n)?;
        if fresh && v.bytes > 0 {
            // SAFETY: the fresh mapping is `bytes` long, all zeros, and ours alone.
            prefault_zeroed(unsafe { std::slice::from_raw_parts_mut(v.ptr.as_ptr().cast::<u8>(), v.bytes) });
        }
        Some(v)
    }

    /// The whole mapping as bytes: the items, then padding up to the page boundary (empty
    /// when there are no items). Page-aligned, a whole number of pages long.
    pub fn page_bytes(&self) -> &[u8] {
        if self.bytes == 0 {
            return &[];
        }
        // SAFETY: the mapping is `bytes` long, readable, and initialised (zeroed or items).
        unsafe { std::slice::from_raw_parts(self.ptr.as_ptr().cast::<u8>(), self.bytes) }
    }
}

/// Writes a zero into every page of `bytes`, which must be all zeros (fresh zeroed memory),
/// on both cores: the page faults are taken now instead of by whoever writes it later. A write
/// without a read: reading first would map the shared zero page, and the write would then fault
/// a second time and shoot down the other core's TLB entry.
pub fn prefault_zeroed(bytes: &mut [u8]) {
    use rayon::prelude::*;
    // SAFETY: a valid, exclusively borrowed byte; volatile so that the store is not elided.
    bytes.par_chunks_mut(PAGE).for_each(|page| unsafe { std::ptr::write_volatile(page.as_mut_ptr(), 0) });
}

#[cfg(unix)]
fn map_zeroed(bytes: usize) -> Option<std::ptr::NonNull<u8>> {
    // SAFETY: an anonymous private mapping; no file, no fixed address.
    let p = unsafe {
        libc::mmap(std::ptr::null_mut(), bytes, libc::PROT_READ | libc::PROT_WRITE, libc::MAP_PRIVATE | libc::MAP_ANONYMOUS, -1, 0)
    };
    if p == libc::MAP_FAILED {
        return None;
    }
    std::ptr::NonNull::new(p.cast())
}

#[cfg(unix)]
fn unmap(ptr: *mut u8, bytes: usize) {
    // SAFETY: the mapping of `map_zeroed`, unmapped once.
    unsafe { libc::munmap(ptr.cast(), bytes) };
}

#[cfg(not(unix))]
fn map_zeroed(bytes: usize) -> Option<std::ptr::NonNull<u8>> {
    let layout = std::alloc::Layout::from_size_align(bytes, PAGE).ok()?;
    // SAFETY: a non-zero size.
    std::ptr::NonNull::new(unsafe { std::alloc::alloc_zeroed(layout) })
}

#[cfg(not(unix))]
fn unmap(ptr: *mut u8, bytes: usize) {
    // SAFETY: allocated by `map_zeroed` with this layout.
    unsafe { std::alloc::dealloc(ptr, std::alloc::Layout::from_size_align_unchecked(bytes, PAGE)) };
}

impl<T: bytemuck::Pod> Drop for PageVec<T> {
    fn drop(&mut self) {
        // A device wait ran out: the driver may still read or write this (imported) memory.
        if crate::base::abandon::is_abandoned() {
            return;
        }
        if self.bytes > 0 {
            spare::give(self.ptr.cast(), self.bytes);
        }
    }
}

/// Freed mappings kept for the next allocation of the same size (the next frame of a
/// benchmark, a sweep's next step), so that it takes no page faults; glibc's malloc does the
/// same for freed large blocks. Bounded: the oldest are unmapped beyond SPARE_BYTES.
mod spare {
    use std::ptr::NonNull;
    use std::sync::Mutex;

    const SPARE_BYTES: usize = 256 << 20;

    struct Mapping(NonNull<u8>, usize);
    // SAFETY: a mapping nobody else references.
    unsafe impl Send for Mapping {}

    static SPARE: Mutex<Vec<Mapping>> = Mutex::new(Vec::new());

    pub(super) fn take(bytes: usize) -> Option<NonNull<u8>> {
        let mut spare = SPARE.lock().unwrap_or_else(|p| p.into_inner());
        let i = spare.iter().rposition(|m| m.1 == bytes)?;
        Some(spare.remove(i).0)
    }

    pub(super) fn give(ptr: NonNull<u8>, bytes: usize) {
        let mut spare = SPARE.lock().unwrap_or_else(|p| p.into_inner());
        spare.push(Mapping(ptr, bytes));
        while spare.iter().map(|m| m.1).sum::<usize>() > SPARE_BYTES {
            let m = spare.remove(0);
            super::unmap(m.0.as_ptr(), m.1);
        }
    }
}

impl<T: bytemuck::Pod> std::ops::Deref for PageVec<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        // SAFETY: `len` items live at `ptr` (dangling but aligned when there are none).
        unsafe { std::slice::from_raw_parts(self.ptr.as_ptr(), self.len) }
    }
}

impl<T: bytemuck::Pod> std::ops::DerefMut for PageVec<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        // SAFETY: as above, and `&mut self` is exclusive.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.as_ptr(), self.len) }
    }
}

impl<T: bytemuck::Pod> Clone for PageVec<T> {
    fn clone(&self) -> Self {
        PageVec::from_slice(self)
    }
}

impl<T: bytemuck::Pod + std::fmt::Debug> std::fmt::Debug for PageVec<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl<'a, T: bytemuck::Pod> IntoIterator for &'a PageVec<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::PageVec;

    #[test]
    fn a_page_vec_is_zeroed_page_aligned_and_whole_pages_long() {
        for n in [1usize, 127, 128, 129, 100_000] {
            let mut v = PageVec::<[f32; 8]>::try_zeroed(n).unwrap();
            assert_eq!(v.len(), n);
            assert!(v.iter().all(|t| *t == [0.0; 8]));
            let b = v.page_bytes();
            assert_eq!(b.as_ptr() as usize % 4096, 0);
            assert_eq!(b.len() % 4096, 0);
            assert!(b.len() >= n * 32 && b.len() < n * 32 + 4096);
            v[n - 1] = [1.0; 8];
            let c = v.clone();
            assert_eq!(&c[..], &v[..]);
            // The padding after the items stays zero.
            assert!(c.page_bytes()[n * 32..].iter().all(|&x| x == 0));
        }
        assert!(PageVec::<u32>::try_zeroed(0).unwrap().page_bytes().is_empty());
    }

    #[test]
    fn a_freed_page_vec_serves_the_next_of_its_size_and_zeroed_means_zeroed() {
        // A size no other test uses, so that the spare mapping is this test's.
        let n = 777_777;
        let mut a = PageVec::<u64>::try_zeroed(n).unwrap();
        a.fill(u64::MAX);
        let at = a.as_ptr();
        drop(a);
        let b = PageVec::<u64>::try_for_overwrite(n).unwrap();
        assert_eq!(b.as_ptr(), at, "the spare mapping is reused");
        drop(b);
        let c = PageVec::<u64>::try_zeroed(n).unwrap();
        assert_eq!(c.as_ptr(), at);
        assert!(c.page_bytes().iter().all(|&x| x == 0), "recycled memory is zeroed by try_zeroed");
    }
}
