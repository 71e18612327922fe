//! `sweep` and `sweep-merge`: a grid of runs, its shards, and their merge.

pub mod grid;
pub mod manifest;
pub mod merge;
