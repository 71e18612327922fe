//! Fuzz target: any text is a valid scenario (whose canonical form loads back
//! to the same scenario) or a refusal; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use uavca_common::Scenario;

fuzz_target!(|text: &str| {
    if let Ok(loaded) = Scenario::load(text, &[]) {
        let again = Scenario::load(&loaded.scenario.to_toml(), &[]).expect("a canonical scenario loads");
        assert_eq!(again.scenario.to_toml(), loaded.scenario.to_toml());
    }
});
