//! Report writing: markdown tables and plots of the benchmark and the stress suite, and the
//! plotting and lettering they draw with.
pub mod bench;
pub mod explorer;
pub mod font;
pub mod plot;
pub mod stress;
