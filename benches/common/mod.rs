//! Settings shared by the criterion benches: few samples (2-core machines, long cases).
use criterion::Criterion;
use std::time::Duration;

pub fn config() -> Criterion {
    Criterion::default().sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3)).without_plots()
}
