//! `bench-policies`: every law on one fixed suite at several link delays.

pub mod aggregate;
pub mod cases;
pub mod figures;
pub mod runs;
pub mod suite;
pub mod tables;
