//! Evaluation and sampling, shared by the lab's commands: the seeded generator and the
//! direction sets (sweeps, singular configurations, random pairs), directions in the frame at
//! N = +z, a BRDF evaluated at (V, L) pairs (the f64 CPU twin or the device), and the
//! directional albedo by quadrature. Sampling and energy checks belong here: they build on
//! these direction sets and evaluations.
pub mod albedo;
pub mod directions;
pub mod evaluator;
pub mod rng;
pub mod samples;

pub use albedo::{directional_albedo, PairEval, ALBEDO_GRID};
pub use directions::{dir, frame, hemisphere_direction, in_plane};
pub use evaluator::Evaluator;
pub use rng::Rng;
pub use samples::{samples, sweep_cosines, well_conditioned, Family, Sample};
