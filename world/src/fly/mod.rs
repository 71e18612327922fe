//! Flying one scenario: the scenario file loader every command uses, and `sim`,
//! the in-process reference on a virtual clock.

pub mod scenario_file;
pub mod sim;
