//! Wall-clock timings as the reports print them.
use std::time::Instant;

/// Milliseconds since `start`.
pub fn ms(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}
