//! The guarantee of `cone` with its guard (`params.cone_guard`, docs/MODEL.md
//! §9 step 8): in a two-vehicle encounter whose tracks cross at 20 degrees
//! or more, cooperative or against an intruder holding its course, at link
//! delays up to 0.06 s with or without compensation, a pair that the
//! physical limit calls recoverable when the law can first act (first
//! detection + delay / dt + 1 ticks) keeps `R_s`. The 20-degree bound is
//! where these 10 000 draws show no loss, not a proof: below it the law can
//! fly side by side past both goals and meet again head on inside `R_d`, and
//! rarely the two vehicles choose different escapes; docs/MODEL.md §9 gives
//! the measured rate.

use proptest::prelude::*;
use uavca_common::engine::flight::Flight;
use uavca_common::model::modes::Other;
use uavca_common::model::scenario::{Override, Scenario};
use uavca_common::record::events::EventKind;
use uavca_common::record::metrics::Pair;
use uavca_common::score::attribution::{lag_ticks, NominalPairs, Verdict};

/// Two vehicles whose tracks cross at `angle` [deg] at the origin, the first
/// `s` from it, the second `s + lag`; the second an intruder at `speed` when given.
fn encounter(angle: f64, s: f64, lag: f64, intruder: Option<f64>, offset: f64) -> Scenario {
    let a = angle.to_radians();
    let (c, sn) = (a.cos(), a.sin());
    let (nx, ny) = (-sn * offset, c * offset);
    let second = match intruder {
        None => format!(
            "[[vehicles]]\nid = 1\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
            -(s + lag) * c + nx,
            -(s + lag) * sn + ny,
            s * c + nx,
            s * sn + ny
        ),
        Some(v) => format!(
            "[[intruders]]\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\nspeed = {v:?}\n",
            -(s + lag) * c + nx,
            -(s + lag) * sn + ny,
            3.0 * s * c + nx,
            3.0 * s * sn + ny
        ),
    };
    let duration = (2.0 * s + lag) / 5.0 + 2.0;
    let text = format!(
        "name = \"pair\"\n[sim]\ndt = 0.01\nduration = {duration:?}\n[params]\npolicy = \"cone\"\ncone_guard = true\n[[vehicles]]\nid = 0\nstart = [{:?}, 0.0]\ngoal = [{:?}, 0.0]\n{second}",
        -s, s
    );
    Scenario::parse(&text, &[]).unwrap().0
}

/// Flies `scenario` with `cone` at `delay`, compensated or not: the pair's
/// verdict at that delay, and its entries into LoS.
fn fly(scenario: &Scenario, delay: f64, compensate: bool) -> (Verdict, u32, f64) {
    let lag = lag_ticks(delay, scenario.sim.dt);
    let pairs = NominalPairs::fly(scenario, &[lag]).unwrap();
    let other = match scenario.intruders.first() {
        Some(t) => t.id,
        None => 1,
    };
    let verdict = pairs.verdict(Pair(0, Other::Vehicle(other)), lag);
    let o = [Override::set("link.delay", delay), Override::set("params.compensate", compensate)];
    let core = Flight::new(&scenario.with(&o).unwrap()).in_process().unwrap();
    let los = core.events().iter().filter(|e| e.kind == EventKind::LosStart).count() as u32;
    (verdict, los, core.metrics().min_separation)
}

#[test]
fn the_165_degree_crossing_keeps_r_s_at_every_delay_up_to_0_06() {
    // `[-5, 0] -> [5, 0]` and `[5.215999, -1.397623] -> [-4.829629, 1.294095]`: the second 0.4 m late.
    let text = "name = \"x165\"\n[sim]\ndt = 0.01\nduration = 4.0\n[params]\npolicy = \"cone\"\ncone_guard = true\n[[vehicles]]\nid = 0\nstart = [-5.0, 0.0]\ngoal = [5.0, 0.0]\n[[vehicles]]\nid = 1\nstart = [5.215999, -1.397623]\ngoal = [-4.829629, 1.294095]\n";
    let s = Scenario::parse(text, &[]).unwrap().0;
    for delay in [0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06] {
        for compensate in [false, true] {
            let (verdict, los, min) = fly(&s, delay, compensate);
            assert_eq!(verdict, Verdict::Law, "delay {delay}");
            assert_eq!(los, 0, "delay {delay} compensate {compensate}: min separation {min}");
        }
    }
}

/// Cases of the property: the release suite flies 10 000 (`PROPTEST_CASES` overrides).
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(10_000)
}

proptest! {
    // A fixed seed: the same 10 000 encounters on every machine.
    #![proptest_config(ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(21),
        ..ProptestConfig::default()
    })]
    #[test]
    fn a_pair_recoverable_when_the_law_can_act_keeps_r_s(
        angle in 20.0..180.0f64,
        s in 2.5..8.0f64,
        lag in 0.0..1.5f64,
        offset in -1.0..1.0f64,
        intruder in proptest::option::weighted(0.3, 2.0..8.0f64),
        delay_ticks in 0u32..=6,
        compensate in any::<bool>(),
    ) {
        let scenario = encounter(angle, s, lag, intruder, offset);
        let delay = delay_ticks as f64 * 0.01;
        let (verdict, los, min) = fly(&scenario, delay, compensate);
        // Only the pairs the limit calls the law's are held to it.
        if verdict == Verdict::Law {
            prop_assert_eq!(los, 0, "min separation {}", min);
        }
    }
}
