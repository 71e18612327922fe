//! Generators for the standard stress cases (docs/MODEL.md §8), written out as scenario files.

use crate::model::params::Params;
use crate::model::rng::{draw_unit, Stream};
use crate::model::scenario::schema::{Clock, ScenarioError};
use crate::model::scenario::schema::{Link, Scenario, ScenarioFile, Sim, VehicleSpec};
use crate::model::scenario::spread::{distance, Spread};
use std::f64::consts::PI;

/// `circle`: N vehicles evenly on a circle, each flying to its antipode.
#[derive(Debug, Clone)]
pub struct CircleSpec {
    pub n: u32,
    pub radius: f64,
    pub dt: f64,
    /// Default: long enough to cross the diameter twice at cruise speed.
    pub duration: Option<f64>,
    pub seed: u64,
    /// Each start moved by up to this much along the circle [m] (seeded); 0 = exact.
    pub jitter: f64,
    pub params: Params,
}

/// `random`: N crossings: starts and goals drawn in a square box, seeded.
#[derive(Debug, Clone)]
pub struct RandomSpec {
    pub n: u32,
    /// Side of the box [m].
    pub size: f64,
    pub dt: f64,
    pub duration: Option<f64>,
    pub seed: u64,
    pub params: Params,
}

fn base(name: String, dt: f64, duration: f64, seed: u64, params: Params) -> ScenarioFile {
    ScenarioFile {
        name,
        sim: Sim { dt, duration, clock: Clock::Lockstep, seed, turnaround: 0.0 },
        params,
        link: Link::default(),
        vehicles: Vec::new(),
        obstacles: Vec::new(),
        intruders: Vec::new(),
    }
}

fn checked(file: ScenarioFile) -> Result<Scenario, ScenarioError> {
    Ok(Scenario::load(&file.to_toml(), &[])?.scenario)
}

/// Builds a `circle` scenario; validated like a file.
pub fn circle(spec: &CircleSpec) -> Result<Scenario, ScenarioError> {
    let duration = spec.duration.unwrap_or(4.0 * spec.radius / spec.params.speed + 2.0);
    let mut s = base(format!("circle-{}", spec.n), spec.dt, duration, spec.seed, spec.params.clone());
    for i in 0..spec.n {
        let shift = if spec.jitter > 0.0 {
            (2.0 * draw_unit(spec.seed, Stream::StartJitter, i as u64, 0, 0) - 1.0) * spec.jitter / spec.radius
        } else {
            0.0
        };
        let a = 2.0 * PI * i as f64 / spec.n as f64 + shift;
        let (c, sn) = (a.cos(), a.sin());
        s.vehicles.push(VehicleSpec {
            id: i,
            start: [spec.radius * c, spec.radius * sn],
            goal: Some([-spec.radius * c, -spec.radius * sn]),
            waypoints: None,
            heading: None,
        });
    }
    checked(s)
}

/// Builds a `random` scenario: starts at least `2 r_conflict_out` apart, each
/// goal at least half the box from its start; seeded and portable.
pub fn random_crossings(spec: &RandomSpec) -> Result<Scenario, ScenarioError> {
    let duration = spec.duration.unwrap_or(2.0 * spec.size * std::f64::consts::SQRT_2 / spec.params.speed + 2.0);
    let mut s = base(format!("random-{}-seed{}", spec.n, spec.seed), spec.dt, duration, spec.seed, spec.params.clone());
    let min_sep = 2.0 * spec.params.r_conflict_out;
    let (mut starts, mut goals) = (Spread::new(min_sep), Spread::new(min_sep));
    let mut counter = 0u64;
    let mut next = |k: u64| {
        counter += 1;
        draw_unit(spec.seed, Stream::Generator, k, counter, 0) * spec.size
    };
    for i in 0..spec.n {
        let mut tries = 0;
        loop {
            tries += 1;
            let st = [next(i as u64), next(i as u64)];
            let g = [next(i as u64), next(i as u64)];
            let len = distance(&st, &g);
            if (starts.far(&st) && goals.far(&g) && len >= spec.size / 2.0) || tries > 10_000 {
                if tries > 10_000 {
                    return Err(ScenarioError::Invalid {
                        key: "random.size".into(),
                        value: spec.size.to_string(),
                        expected: format!("a box large enough for {} vehicles {min_sep} m apart", spec.n),
                    });
                }
                starts.insert(st);
                goals.insert(g);
                s.vehicles.push(VehicleSpec { id: i, start: st, goal: Some(g), waypoints: None, heading: None });
                break;
            }
        }
    }
    checked(s)
}
