//! Whether the device was abandoned (a wait ran out: src/vk/timeout.rs). From then on nothing
//! the device may still touch is freed: every Drop that would touch device-visible memory (the
//! device layer's objects, `alloc::PageVec`) reads this flag and leaks instead.
use std::sync::atomic::{AtomicBool, Ordering};

static ABANDONED: AtomicBool = AtomicBool::new(false);

/// Whether some wait of this process ran out (cheap: for Drop impls).
pub fn is_abandoned() -> bool {
    ABANDONED.load(Ordering::Acquire)
}

/// Records that the device is abandoned; there is no way back.
pub fn set_abandoned() {
    ABANDONED.store(true, Ordering::Release);
}
