//! The cases of the policy suite, the same for every policy, and the link
//! delays it flies them at: the tuning suite (the paper's scenarios, head-on,
//! crossings, circles, seeded random crossings, an obstacle and intruders)
//! and the evaluation set that no tuning touches.

use crate::fly::scenario_file;
use anyhow::{Context, Result};
use std::path::Path;
use uavca_common::model::params::Params;
use uavca_common::model::scenario::{
    circle, eval_case, random_crossings, train_case, CircleSpec, RandomSpec, ScenarioError, EVAL_FAMILIES, EVAL_SEEDS,
    TRAIN_SEEDS,
};
use uavca_common::Scenario;

/// The link delays of the full suite [s]: whole ticks, through the head-on
/// budget of the feasibility section (0.076 s at the paper's numbers) and past it.
pub const DELAYS: &[f64] = &[0.0, 0.02, 0.04, 0.06, 0.08, 0.1];
pub(super) const QUICK_DELAYS: &[f64] = &[0.0, 0.05];

/// The families of the tuning suite, in table order.
pub const FAMILIES: &[&str] = &["paper", "head-on", "crossing", "circle", "random", "obstacles+intruders"];

/// The families of `set`, in table order.
pub fn families(set: Set) -> &'static [&'static str] {
    match set {
        Set::Tune => FAMILIES,
        Set::Train | Set::Eval => EVAL_FAMILIES,
    }
}

/// Which set of cases to fly: the tuning suite and the training draws, free
/// to iterate on, or the evaluation set, flown only to report (docs/MODEL.md §14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Set {
    Tune,
    Train,
    Eval,
}

impl Set {
    pub fn as_str(self) -> &'static str {
        match self {
            Set::Tune => "tune",
            Set::Train => "train",
            Set::Eval => "eval",
        }
    }
}

/// The cases of `set`; `quick` is the subset CI runs.
pub fn cases(repo: &Path, set: Set, quick: bool) -> Result<Vec<Case>> {
    match set {
        Set::Tune => suite(repo, quick),
        Set::Train => drawn_cases(train_case, TRAIN_SEEDS.end - TRAIN_SEEDS.start, quick),
        Set::Eval => eval_cases(quick),
    }
}

/// The evaluation set, or its first 48 cases (six of each family) when `quick`.
pub fn eval_cases(quick: bool) -> Result<Vec<Case>> {
    drawn_cases(eval_case, EVAL_SEEDS.end - EVAL_SEEDS.start, quick)
}

/// The `n` cases `make` draws, or their first 48 (six of each family) when `quick`.
fn drawn_cases(
    make: fn(u64) -> Result<(&'static str, Scenario), ScenarioError>,
    n: u64,
    quick: bool,
) -> Result<Vec<Case>> {
    let n = if quick { n.min(6 * EVAL_FAMILIES.len() as u64) } else { n };
    (0..n)
        .map(|k| {
            let (group, scenario) = make(k).with_context(|| format!("making drawn case {k}"))?;
            Ok(case(group, scenario.name.clone(), scenario))
        })
        .collect()
}

/// One case of the suite.
#[derive(Debug, Clone)]
pub struct Case {
    pub group: &'static str,
    pub name: String,
    pub scenario: Scenario,
}

/// A case of `group` named `name`.
fn case(group: &'static str, name: impl Into<String>, scenario: Scenario) -> Case {
    Case { group, name: name.into(), scenario }
}

/// A scenario shipped in `repo/scenarios/`.
fn shipped(repo: &Path, name: &str) -> Result<Scenario> {
    scenario_file::load(&repo.join("scenarios").join(format!("{name}.toml")), &[])
}

/// A case written inline, as scenario TOML.
fn inline(text: &str) -> Result<Scenario> {
    Ok(Scenario::load(text, &[]).context("building a suite case")?.scenario)
}

/// Two vehicles whose straight tracks cross at the origin at the same time,
/// `angle` [deg] between their headings (180 = head on), each starting 5 m out.
fn crossing(angle: f64) -> Result<Scenario> {
    let a = angle.to_radians();
    let (c, s) = (5.0 * a.cos(), 5.0 * a.sin());
    inline(&format!(
        "name = \"crossing-{angle}\"\n[sim]\ndt = 0.01\nduration = 4.0\n[[vehicles]]\nid = 0\nstart = [-5.0, 0.0]\ngoal = [5.0, 0.0]\n[[vehicles]]\nid = 1\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
        -c, -s, c, s
    ))
}

/// The suite; `quick` is the subset CI runs.
pub fn suite(repo: &Path, quick: bool) -> Result<Vec<Case>> {
    let mut cases = paper_cases(repo, quick)?;
    cases.extend(head_on_cases(repo, quick)?);
    cases.extend(crossing_cases(quick)?);
    cases.extend(circle_cases(quick)?);
    cases.extend(random_cases(quick)?);
    if !quick {
        cases.extend(obstacle_and_intruder_cases(repo)?);
    }
    Ok(cases)
}

/// The paper's scenarios: 5.2, and 5.1 in the full suite.
fn paper_cases(repo: &Path, quick: bool) -> Result<Vec<Case>> {
    let mut cases = vec![case("paper", "paper-5.2", shipped(repo, "paper-5.2")?)];
    if !quick {
        cases.push(case("paper", "paper-5.1", shipped(repo, "paper-5.1")?));
    }
    Ok(cases)
}

/// Head on: the shipped case, and in the full suite one started inside the limit.
fn head_on_cases(repo: &Path, quick: bool) -> Result<Vec<Case>> {
    let mut cases = vec![case("head-on", "head-on", shipped(repo, "head-on")?)];
    if !quick {
        // Started 2 m apart, inside the head-on limit (sqrt(5) m): no law can keep R_s.
        cases.push(case(
            "head-on",
            "head-on-inside-limit",
            inline("name = \"head-on-inside-limit\"\n[sim]\ndt = 0.01\nduration = 3.0\n[[vehicles]]\nid = 0\nstart = [-1.0, 0.0]\ngoal = [6.0, 0.0]\n[[vehicles]]\nid = 1\nstart = [1.0, 0.0]\ngoal = [-6.0, 0.0]\n")?,
        ));
    }
    Ok(cases)
}

/// Two vehicles crossing at each angle of the suite.
fn crossing_cases(quick: bool) -> Result<Vec<Case>> {
    let angles: &[f64] = if quick { &[90.0] } else { &[30.0, 60.0, 90.0, 120.0, 150.0] };
    angles.iter().map(|&a| Ok(case("crossing", format!("crossing-{a}"), crossing(a)?))).collect()
}

/// Vehicles on a circle, each flying to the opposite point, at each size of the suite.
fn circle_cases(quick: bool) -> Result<Vec<Case>> {
    let circles: &[u32] = if quick { &[8] } else { &[4, 8, 16, 32] };
    let mut cases = Vec::new();
    for &n in circles {
        let radius = (n as f64 * 0.5).max(5.0);
        let s = circle(&CircleSpec {
            n,
            radius,
            dt: 0.01,
            duration: None,
            seed: 1,
            jitter: 0.0,
            params: Params::default(),
        })?;
        cases.push(case("circle", format!("circle-{n}"), s));
    }
    Ok(cases)
}

/// Seeded random crossings of 2 to 6 vehicles.
fn random_cases(quick: bool) -> Result<Vec<Case>> {
    let randoms = if quick { 5 } else { 100 };
    let mut cases = Vec::new();
    for seed in 1..=randoms {
        let n = 2 + (seed as u32 - 1) % 5;
        let s =
            random_crossings(&RandomSpec { n, size: 12.0, dt: 0.01, duration: None, seed, params: Params::default() })?;
        cases.push(case("random", format!("random-{n}-seed{seed}"), s));
    }
    Ok(cases)
}

/// An overtaking, an obstacle on the track and intruders (full suite only).
fn obstacle_and_intruder_cases(repo: &Path) -> Result<Vec<Case>> {
    const GROUP: &str = "obstacles+intruders";
    Ok(vec![
        case(GROUP, "overtaking", shipped(repo, "overtaking")?),
        case(
            GROUP,
            "obstacle-on-track",
            inline("name = \"obstacle-on-track\"\n[sim]\ndt = 0.01\nduration = 4.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n[[obstacles]]\ncenter = [5.0, 0.05]\nradius = 0.5\n")?,
        ),
        case(
            GROUP,
            "intruder-crossing",
            inline("name = \"intruder-crossing\"\n[sim]\ndt = 0.01\nduration = 4.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n[[intruders]]\nstart = [5.0, -5.0]\ngoal = [5.0, 5.0]\n")?,
        ),
        // An intruder that flies through an obstacle and across the vehicle's track:
        // its meeting with the obstacle is no law's loss.
        case(
            GROUP,
            "intruder-through-obstacle",
            inline("name = \"intruder-through-obstacle\"\n[sim]\ndt = 0.01\nduration = 4.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n[[obstacles]]\ncenter = [5.0, 4.0]\nradius = 0.5\n[[intruders]]\nstart = [5.0, 9.0]\ngoal = [5.0, -5.0]\n")?,
        ),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_evaluation_set_shares_no_seed_and_no_name_with_the_tuning_suite_or_the_training_draws() {
        let repo = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
        let tune = suite(&repo, false).unwrap();
        let eval = eval_cases(false).unwrap();
        assert!(eval.len() >= 2000);
        let tune_seeds: Vec<u64> = tune.iter().map(|c| c.scenario.sim.seed).collect();
        assert!(tune_seeds.iter().all(|s| !EVAL_SEEDS.contains(s)), "{tune_seeds:?}");
        assert!(eval.iter().all(|c| EVAL_SEEDS.contains(&c.scenario.sim.seed)));
        let train = cases(&repo, Set::Train, false).unwrap();
        assert!(train.iter().all(|c| TRAIN_SEEDS.contains(&c.scenario.sim.seed)));
        const { assert!(TRAIN_SEEDS.end <= EVAL_SEEDS.start || TRAIN_SEEDS.start >= EVAL_SEEDS.end) };
        let names: std::collections::BTreeSet<&str> = tune.iter().chain(&train).map(|c| c.name.as_str()).collect();
        assert_eq!(names.len(), tune.len() + train.len(), "names repeat within the tuning material");
        assert!(eval.iter().all(|c| !names.contains(c.name.as_str())));
        // Seeded: the same set twice.
        let again = eval_cases(false).unwrap();
        assert!(eval.iter().zip(&again).all(|(a, b)| a.scenario == b.scenario));
        // Every family of the evaluation set is flown, each with the same share.
        for f in EVAL_FAMILIES {
            assert_eq!(eval.iter().filter(|c| c.group == *f).count(), eval.len() / EVAL_FAMILIES.len(), "{f}");
        }
    }
}
