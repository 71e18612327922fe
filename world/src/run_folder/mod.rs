//! The run folder, written as the run flies: the folder itself and its summary
//! (`output`), the two writer threads (`writer`), the MCAP log (`mcap`).

pub mod mcap;
pub mod output;
pub mod writer;
