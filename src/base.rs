//! Foundations that know nothing about shading: fallible allocations, output files, the on-disk
//! cache, the precisions.
pub mod abandon;
pub mod alloc;
pub mod cache;
pub mod fsutil;
pub mod precision;
pub mod timing;
