//! Scenario parsing and validation: every refusal names its key.

use super::*;
use crate::model::geometry::Vec2;
use crate::model::params::Params;

const BASE: &str = r#"
name = "t"
[sim]
dt = 0.01
duration = 2.0
[[vehicles]]
id = 0
start = [0.0, 0.0]
goal = [10.0, 10.0]
[[vehicles]]
id = 1
start = [10.0, 0.0]
goal = [0.0, 10.0]
"#;

fn err(text: &str, overrides: &[&str]) -> String {
    match Override::all(overrides).and_then(|o| Scenario::parse(text, &o)) {
        Ok(_) => panic!("accepted: {text} {overrides:?}"),
        Err(e) => e.to_string(),
    }
}

fn refused_naming(overrides: &[&str], key: &str) {
    let m = err(BASE, overrides);
    assert!(m.contains(key), "error for {overrides:?} does not name `{key}`: {m}");
}

#[test]
fn base_parses_with_paper_defaults() {
    let (s, w) = Scenario::parse(BASE, &[]).unwrap();
    assert_eq!(s.params, Params::default());
    assert!(w.is_empty());
    assert_eq!(s.ticks(), 200);
    assert_eq!(s.sim.seed, 1);
}

#[test]
fn validation_errors_name_the_key() {
    refused_naming(&["params.r_safe=0"], "params.r_safe");
    refused_naming(&["params.r_safe=-1"], "params.r_safe");
    refused_naming(&["params.r_detect=0"], "params.r_detect");
    refused_naming(&["params.r_conflict_out=1.49"], "params.r_conflict_out");
    refused_naming(&["params.r_conflict_out=1.0"], "params.r_conflict_out");
    refused_naming(&["params.r_safe=1.6"], "params.r_safe");
    refused_naming(&["sim.dt=0"], "sim.dt");
    refused_naming(&["sim.dt=-0.01"], "sim.dt");
    refused_naming(&["vehicles.1.id=0"], "vehicles[1].id");
    refused_naming(&["vehicles.0.goal=[0.0, 0.0]"], "vehicles[0].goal");
    refused_naming(&["params.r_safe=\"abc\""], "params.r_safe");
    refused_naming(&["params.r_safe=abc"], "params.r_safe");
    refused_naming(&["params.policy=warp"], "params.policy");
    refused_naming(&["params.colour=1"], "params.colour");
    refused_naming(&["link.loss=1.5"], "link.loss");
    refused_naming(&["vehicles.5.id=3"], "vehicles.5.id");
    refused_naming(&["name=\"../..\""], "name");
    refused_naming(&["name=\"a/b\""], "name");
    refused_naming(&["link.delay=1e20"], "link.delay");
    refused_naming(&["sim.turnaround=2.0"], "sim.turnaround");
    refused_naming(&["sim.turnaround=-1.0"], "sim.turnaround");
}

#[test]
fn messages_say_value_and_expectation() {
    let m = err(BASE, &["params.r_conflict_out=1.0"]);
    assert!(m.contains("1") && m.contains("at least params.r_conflict_in (1.5)"), "{m}");
    // Equal radii are the degenerate buffer of width zero, allowed.
    assert!(Scenario::parse(BASE, &Override::all(&["params.r_conflict_out=1.5"]).unwrap()).is_ok());
    let m = err(BASE, &["params.policy=warp"]);
    assert!(m.contains("warp") && m.contains("paper"), "{m}");
}

#[test]
fn missing_required_keys_are_named() {
    for (cut, key) in [("dt = 0.01\n", "sim.dt"), ("name = \"t\"\n", "name"), ("duration = 2.0\n", "sim.duration")] {
        let text = BASE.replacen(cut, "", 1);
        let m = err(&text, &[]);
        assert!(m.contains(key) && m.contains("missing"), "{m}");
    }
    let text = BASE.replacen("start = [0.0, 0.0]\n", "", 1);
    let m = err(&text, &[]);
    assert!(m.contains("vehicles[0].start"), "{m}");
}

#[test]
fn unknown_keys_in_the_file_are_refused() {
    let m = err(&BASE.replace("[sim]\n", "[sim]\nspeed_of_light = 3\n"), &[]);
    assert!(m.contains("sim.speed_of_light"), "{m}");
    let m = err(&format!("{BASE}\n[extra]\nx = 1\n"), &[]);
    assert!(m.contains("extra"), "{m}");
    let m = err("name = \"t\"\n[sim\n", &[]);
    assert!(m.contains("TOML"), "{m}");
}

#[test]
fn overrides_apply_and_validate() {
    let o = vec!["params.policy=none".to_string(), "link.delay=0.05".into(), "vehicles.1.start=[9.0, 1.0]".into()];
    let (s, _) = Scenario::parse(BASE, &Override::all(&o).unwrap()).unwrap();
    assert_eq!(s.params.policy, crate::model::params::PolicyName::None);
    assert_eq!(s.link.delay, 0.05);
    assert_eq!(s.vehicles[1].start, Vec2::new(9.0, 1.0));
    assert!(err(BASE, &["nokey"]).contains("KEY=VALUE"));
}

#[test]
fn premise_warning_names_the_numbers() {
    let (_, w) = Scenario::parse(BASE, &Override::all(&["params.omega_max=2"]).unwrap()).unwrap();
    assert_eq!(w.len(), 1);
    assert!(w[0].0.contains("r_safe = 1") && w[0].0.contains("2.5"), "{}", w[0]);
}

#[test]
fn written_scenario_reads_back_identical() {
    let text =
        format!("{BASE}\n[[obstacles]]\ncenter = [2.0, 3.0]\n[[intruders]]\nstart = [12.0, 0.1]\ngoal = [0.0, 12.0]\n");
    let (s, _) =
        Scenario::parse(&text, &Override::all(&["params.speed=5.000000000000001", "params.v_max=6"]).unwrap()).unwrap();
    assert_eq!(s.intruders[0].id, 1000);
    let (back, _) = Scenario::parse(&s.to_toml(), &[]).unwrap();
    assert_eq!(back, s);
    assert_eq!(back.to_toml(), s.to_toml());
}

#[test]
fn a_vehicles_manifest_holds_it_alone_and_reads_back_identical() {
    // Vehicle 1200 moves the intruders' default ids to 1201: the trimmed
    // scenario must keep that id although its own largest vehicle id is 0.
    let text = format!(
        "{BASE}\n[[vehicles]]\nid = 1200\nstart = [5.0, 0.0]\ngoal = [5.0, 10.0]\n[[obstacles]]\ncenter = [2.0, 3.0]\n[[intruders]]\nstart = [12.0, 0.1]\ngoal = [0.0, 12.0]\n"
    );
    let (s, _) = Scenario::parse(&text, &[]).unwrap();
    assert_eq!(s.intruders[0].id, 1201);
    let own = s.for_vehicle(0).unwrap();
    assert_eq!(own.vehicles, vec![s.vehicles[0].clone()]);
    assert_eq!((&own.intruders, &own.obstacles, &own.params), (&s.intruders, &s.obstacles, &s.params));
    assert_eq!(Scenario::parse(&own.to_toml(), &[]).unwrap().0, own);
    assert!(s.for_vehicle(1201).is_none() && s.for_vehicle(7).is_none());
}

#[test]
fn intruder_ids_must_not_clash() {
    let text = format!("{BASE}\n[[intruders]]\nid = 1\nstart = [12.0, 0.0]\ngoal = [0.0, 12.0]\n");
    assert!(err(&text, &[]).contains("intruders[0].id"));
}

#[test]
fn generators_are_valid_and_seeded() {
    let c = circle(&CircleSpec {
        n: 8,
        radius: 10.0,
        dt: 0.01,
        duration: None,
        seed: 1,
        jitter: 0.0,
        params: Params::default(),
    })
    .unwrap();
    assert_eq!(c.vehicles.len(), 8);
    let v = &c.vehicles[2];
    assert!((v.start.x + v.goal().x).abs() < 1e-12);
    let spec = RandomSpec { n: 5, size: 20.0, dt: 0.01, duration: None, seed: 3, params: Params::default() };
    let a = random_crossings(&spec).unwrap();
    let b = random_crossings(&spec).unwrap();
    assert_eq!(a, b);
    let c2 = random_crossings(&RandomSpec { seed: 4, ..spec }).unwrap();
    assert_ne!(a.vehicles, c2.vehicles);
}

mod fuzz {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        /// Any text is a scenario or a refusal, never a panic.
        #[test]
        fn any_text_parses_or_is_refused(text in "\\PC{0,400}") {
            let _ = Scenario::load(&text, &[]);
        }

        /// Any override of the valid base is applied or refused, never a panic;
        /// what is accepted writes out and reads back to the same scenario.
        #[test]
        fn any_override_is_applied_or_refused(key in "[a-z_.0-9]{0,24}", value in "\\PC{0,24}") {
            if let Ok(loaded) = Override::parse(&format!("{key}={value}")).and_then(|o| Scenario::load(BASE, &[o])) {
                let again = Scenario::load(&loaded.scenario.to_toml(), &[]).unwrap();
                prop_assert_eq!(again.scenario, loaded.scenario);
            }
        }

        /// Numbers anywhere in the schema: huge, tiny, negative, NaN, inf.
        #[test]
        fn any_number_in_any_numeric_key_is_safe(
            key in prop::sample::select(vec!["sim.dt", "sim.duration", "sim.turnaround", "params.speed", "params.omega_max", "params.r_safe", "params.r_detect", "link.delay", "link.jitter", "link.loss", "params.stale_after"]),
            value in prop::sample::select(vec!["1e308", "-1e308", "1e-308", "0", "-0.0", "nan", "inf", "-inf", "1e20", "3"]),
        ) {
            let _ = Scenario::load(BASE, &[Override::parse(&format!("{key}={value}")).unwrap()]);
        }
    }
}

/// `BASE` with its second vehicle renumbered `id`, and two intruders (the second's id given as `second`).
fn with_vehicle_id(id: u32, second: Option<u32>) -> String {
    let text = BASE.replace("id = 1\n", &format!("id = {id}\n"));
    let second = second.map(|i| format!("id = {i}\n")).unwrap_or_default();
    format!("{text}\n[[intruders]]\nstart = [12.0, 0.1]\ngoal = [0.0, 12.0]\n[[intruders]]\n{second}start = [0.0, 12.0]\ngoal = [12.0, 0.0]\n")
}

#[test]
fn vehicle_ids_from_1000_fly_and_intruders_number_on_after_them() {
    // Vehicles below 1000: the intruders keep 1000 + index, as every earlier file did.
    let (s, _) = Scenario::parse(&with_vehicle_id(7, None), &[]).unwrap();
    assert_eq!(s.intruders.iter().map(|t| t.id).collect::<Vec<_>>(), vec![1000, 1001]);
    // A vehicle at 1000 or beyond is a vehicle: the intruders start after the largest vehicle id.
    let (s, _) = Scenario::parse(&with_vehicle_id(2999, None), &[]).unwrap();
    assert_eq!(s.vehicle_ids(), vec![0, 2999]);
    assert_eq!(s.intruders.iter().map(|t| t.id).collect::<Vec<_>>(), vec![3000, 3001]);
    assert!(!s.is_intruder(2999) && s.is_intruder(3000));
    let (s, _) = Scenario::parse(&with_vehicle_id(1000, None), &[]).unwrap();
    assert!(!s.is_intruder(1000) && s.is_intruder(1001) && s.is_intruder(1002));
    // Written out and read back, the default ids stay default and the same.
    let toml = s.to_toml();
    assert!(!toml.contains("id = 1001"), "a default intruder id is not written: {toml}");
    assert_eq!(Scenario::parse(&toml, &[]).unwrap().0, s);
    // An explicit id keeps its value and is written, whatever the range.
    let (s, _) = Scenario::parse(&with_vehicle_id(2999, Some(5)), &[]).unwrap();
    assert_eq!(s.intruders.iter().map(|t| t.id).collect::<Vec<_>>(), vec![3000, 5]);
    assert_eq!(Scenario::parse(&s.to_toml(), &[]).unwrap().0, s);
    // A vehicle id at the top of the range leaves no default intruder id: refused, naming the key.
    let e = err(&with_vehicle_id(u32::MAX, None), &[]);
    assert!(e.contains("intruders[0].id") && e.contains("give one"), "{e}");
    // And an explicit clash with a vehicle is still refused.
    assert!(err(&with_vehicle_id(2999, Some(2999)), &[]).contains("intruders[1].id"));
}

#[test]
fn a_run_beyond_the_work_bounds_is_refused_at_either_bound_and_not_below() {
    refused_naming(&["sim.dt=1e-300"], "sim.duration / sim.dt");
    // 2 s at 2e-7 s: exactly the tick bound is accepted, one more tick is not.
    let at = format!("sim.dt={:?}", 2.0 / MAX_TICKS as f64);
    assert!(Scenario::parse(BASE, &Override::all(&[at.as_str()]).unwrap()).is_ok(), "{at}");
    refused_naming(&[&format!("sim.dt={:?}", 2.0 / (MAX_TICKS + 1) as f64)], "at most 1e7 ticks");
    // At the tick bound, 100 vehicles are exactly the vehicle-tick bound; 101 are beyond it.
    let fleet = |n: u32| {
        let mut text = String::from("name = \"fleet\"\n[sim]\ndt = 0.01\nduration = 100000.0\n");
        for id in 0..n {
            text += &format!("[[vehicles]]\nid = {id}\nstart = [{}.0, 0.0]\ngoal = [{}.0, 50.0]\n", 3 * id, 3 * id);
        }
        text
    };
    assert_eq!(MAX_TICKS * 100, MAX_VEHICLE_TICKS);
    assert!(Scenario::parse(&fleet(100), &[]).is_ok());
    let e = err(&fleet(101), &[]);
    assert!(e.contains("vehicle-ticks") && e.contains("at most 1e9"), "{e}");
}
