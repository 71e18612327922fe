//! `bench`: every performance figure beside its anchor, in one run, and its
//! section of BENCHMARKS.md.

pub mod command;
pub mod fleet;
pub mod flights;
pub mod floor;
pub mod goals;
pub mod live;
pub mod measure;
pub mod proc_sample;
pub mod render;
pub mod rows;
