//! The lab: commands that fly many runs, measure, or write documents. Each
//! command is one module or folder holding its measurement and its renderer.

pub mod bench;
pub mod bench_policies;
pub mod bench_sim;
pub mod feasibility;
pub mod gen;
pub mod markdown;
pub mod pool;
pub mod report;
pub mod summarize;
pub mod sweep;
pub mod table;
