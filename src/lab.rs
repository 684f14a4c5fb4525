//! The lab's commands: render, compare, sweep, bench, stress, explore, sampling and the BRDF folder
//! report, with the work limits they check before starting and their man pages.
pub mod bench;
pub mod compare;
pub mod energy;
pub mod explore;
pub mod fit;
pub mod folder;
pub mod images;
pub mod limits;
pub mod manpage;
pub mod render;
pub mod sampling;
pub mod stress;
pub mod subjects;
pub mod sweep;
pub mod sweep_grid;
pub mod tabulate;
