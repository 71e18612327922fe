//! Fuzz target: `--set KEY=VALUE` overrides (one per line of the input) on the
//! paper's scenario 5.2 are applied and validated, or refused; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use uavca_common::Scenario;

const BASE: &str = include_str!("../../scenarios/paper-5.2.toml");

fuzz_target!(|text: &str| {
    let overrides: Vec<String> = text.lines().take(8).map(String::from).collect();
    if let Ok(loaded) = Scenario::load(BASE, &overrides) {
        Scenario::load(&loaded.scenario.to_toml(), &[]).expect("an overridden scenario's canonical form loads");
    }
});
