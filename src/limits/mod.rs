//! Limits checked before any work: how many parameters the generated shader can take
//! (`params`, when a file is read) and the products of counts a user controls (`work`, when a
//! command starts).
mod params;
mod work;

pub use params::*;
pub use work::*;
