//! The scenario schema (docs/MODEL.md §8): parsed once, validated once, then trusted.
//!
//! A scenario file is TOML; unknown keys are refused, and every default lives
//! in one place: the `Default` impls of [`schema`] and [`crate::model::params`].

mod eval;
mod generate;
mod load;
pub mod overrides;
mod schema;
mod spread;
mod validate;

pub use eval::{eval_case, train_case, EVAL_FAMILIES, EVAL_SEEDS, TRAIN_SEEDS};
pub use generate::{circle, random_crossings, CircleSpec, RandomSpec};
pub use load::Loaded;
pub use overrides::Override;
pub use schema::*;
pub use validate::{Warning, MAX_TICKS, MAX_VEHICLE_TICKS};

#[cfg(test)]
mod tests;
