//! Report writing: markdown tables and plots of the benchmark and the stress suite, and the
//! plots they draw (plotters, one embedded font).
pub mod bench;
pub mod explorer;
pub mod html;
pub mod plot;
pub mod stress;
