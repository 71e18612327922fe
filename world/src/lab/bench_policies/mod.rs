//! `bench-policies`: every law on one fixed suite at several link delays.

pub mod suite;
