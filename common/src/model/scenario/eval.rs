//! The evaluation set (docs/MODEL.md §14): encounters no tuning touches, made
//! by one generator from the seed range [`EVAL_SEEDS`]. Case `k` draws its
//! geometry from seed `EVAL_SEEDS.start + k` and belongs to family
//! `k % EVAL_FAMILIES.len()`; its name is `eval-<family>-<k>`. The tuning
//! suite's seeds (1 to 100) and names lie outside both, which a test pins.
//!
//! Every encounter is turned by a random bearing, so no family has a
//! preferred axis; vehicles fly at `params.speed`, intruders at their own.

use crate::model::params::Params;
use crate::model::rng::{draw_unit, Stream};
use crate::model::scenario::generate::{random_crossings, RandomSpec};
use crate::model::scenario::schema::{
    Clock, IntruderSpec, Link, Obstacle, Scenario, ScenarioError, ScenarioFile, Sim, VehicleSpec,
};
use std::f64::consts::PI;
use std::ops::Range;

/// The seeds of the evaluation set: one case per seed.
pub const EVAL_SEEDS: Range<u64> = 1_000_000..1_002_400;

/// The seeds of the training draws: the same generator at seeds of their own,
/// named `train-<family>-<k>`. They are tuning material, like the handmade
/// suite: the handmade suite has no jittered circle, no fleet above 6 and no
/// shallow crossing, so a law judged on it alone is judged blind where the
/// evaluation set fails it.
pub const TRAIN_SEEDS: Range<u64> = 2_000_000..2_000_160;

/// The families of the evaluation set, in the order cases cycle through them.
pub const EVAL_FAMILIES: &[&str] =
    &["random", "circle", "crossing", "head-on", "overtaking", "overtaken", "intruder", "obstacle"];

/// The tick of every case [s].
const DT: f64 = 0.01;

/// Case `k`'s draws: uniform numbers in `[0, 1)`, one per index.
struct Draws {
    seed: u64,
}

impl Draws {
    fn u(&self, i: u64) -> f64 {
        draw_unit(self.seed, Stream::Evaluation, i, 0, 0)
    }
    /// Uniform in `[lo, hi)`.
    fn range(&self, i: u64, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.u(i)
    }
    /// Uniform integer in `lo..=hi`.
    fn int(&self, i: u64, lo: u32, hi: u32) -> u32 {
        lo + ((hi - lo + 1) as f64 * self.u(i)).floor().min((hi - lo) as f64) as u32
    }
}

/// A point rotated by `bearing` about the origin.
fn turned(p: [f64; 2], bearing: f64) -> [f64; 2] {
    let (s, c) = bearing.sin_cos();
    [c * p[0] - s * p[1], s * p[0] + c * p[1]]
}

/// The file of a case, its vehicles and intruders added by the family.
struct Builder {
    file: ScenarioFile,
    bearing: f64,
}

impl Builder {
    fn new(name: String, seed: u64, duration: f64) -> Self {
        let file = ScenarioFile {
            name,
            sim: Sim { dt: DT, duration, clock: Clock::Lockstep, seed, turnaround: 0.0 },
            params: Params::default(),
            link: Link::default(),
            vehicles: Vec::new(),
            obstacles: Vec::new(),
            intruders: Vec::new(),
        };
        Builder { file, bearing: 0.0 }
    }
    fn vehicle(&mut self, start: [f64; 2], goal: [f64; 2]) {
        let id = self.file.vehicles.len() as u32;
        let (start, goal) = (turned(start, self.bearing), turned(goal, self.bearing));
        self.file.vehicles.push(VehicleSpec { id, start, goal: Some(goal), waypoints: None, heading: None });
    }
    fn intruder(&mut self, start: [f64; 2], goal: [f64; 2], speed: f64) {
        let (start, goal) = (turned(start, self.bearing), turned(goal, self.bearing));
        self.file.intruders.push(IntruderSpec { id: None, start, goal, speed: Some(speed) });
    }
    fn obstacle(&mut self, center: [f64; 2], radius: f64) {
        self.file.obstacles.push(Obstacle { center: turned(center, self.bearing), radius });
    }
    fn build(self) -> Result<Scenario, ScenarioError> {
        Ok(Scenario::load(&self.file.to_toml(), &[])?.scenario)
    }
}

/// How long a flight of `length` metres takes at `params.speed`, with room to avoid [s].
fn duration_for(length: f64) -> f64 {
    1.6 * length / Params::default().speed + 2.0
}

/// Case `k` of the evaluation set (`k < EVAL_SEEDS.end - EVAL_SEEDS.start`): its family and scenario.
pub fn eval_case(k: u64) -> Result<(&'static str, Scenario), ScenarioError> {
    drawn_case("eval", EVAL_SEEDS.start + k, k)
}

/// Case `k` of the training draws (`k < TRAIN_SEEDS.end - TRAIN_SEEDS.start`): its family and scenario.
pub fn train_case(k: u64) -> Result<(&'static str, Scenario), ScenarioError> {
    drawn_case("train", TRAIN_SEEDS.start + k, k)
}

/// Case `k` of a drawn set named `set`, from `seed`.
fn drawn_case(set: &str, seed: u64, k: u64) -> Result<(&'static str, Scenario), ScenarioError> {
    let family = EVAL_FAMILIES[(k % EVAL_FAMILIES.len() as u64) as usize];
    let d = Draws { seed };
    let name = format!("{set}-{family}-{k}");
    let scenario = match family {
        "random" => random(&d, name, seed),
        "circle" => circle(&d, name, seed),
        "crossing" => crossing(&d, name, seed),
        "head-on" => head_on(&d, name, seed),
        "overtaking" => overtaking(&d, name, seed),
        "overtaken" => overtaken(&d, name, seed),
        "intruder" => intruder(&d, name, seed),
        _ => obstacle(&d, name, seed),
    }?;
    Ok((family, scenario))
}

/// A seeded random fleet of 2 to 20 crossing a box, from sparse to dense.
fn random(d: &Draws, name: String, seed: u64) -> Result<Scenario, ScenarioError> {
    let n = d.int(0, 2, 20);
    // Starts and goals 2 R_c_out = 4 m apart need about 5.5 m of box per sqrt(n) at the densest.
    let size = (n as f64).sqrt() * d.range(1, 5.5, 10.0);
    let spec = RandomSpec { n, size: size.max(8.0), dt: DT, duration: None, seed, params: Params::default() };
    let mut s = random_crossings(&spec)?;
    s.name = name;
    Ok(s)
}

/// 3 to 16 vehicles near a circle, each flying to near its antipode, start
/// and goal each moved along and across the circle.
fn circle(d: &Draws, name: String, seed: u64) -> Result<Scenario, ScenarioError> {
    let n = d.int(0, 3, 16);
    let radius = (0.5 * n as f64).max(5.0) * d.range(1, 1.0, 1.6);
    let mut b = Builder::new(name, seed, duration_for(2.0 * radius));
    b.bearing = d.range(2, 0.0, 2.0 * PI);
    for i in 0..n as u64 {
        let spacing = 2.0 * PI / n as f64;
        let at = |j: u64, r: f64| {
            let a = spacing * i as f64 + d.range(10 + 4 * i + j, -0.25, 0.25) * spacing;
            [r * a.cos(), r * a.sin()]
        };
        let start = at(0, radius + d.range(11 + 4 * i, -0.5, 0.5));
        let g = at(2, radius + d.range(13 + 4 * i, -0.5, 0.5));
        b.vehicle(start, [-g[0], -g[1]]);
    }
    b.build()
}

/// Two vehicles whose tracks cross at 10 to 170 degrees, the second 0 to 1.5 m late.
fn crossing(d: &Draws, name: String, seed: u64) -> Result<Scenario, ScenarioError> {
    let angle = d.range(0, 10.0, 170.0).to_radians();
    let s = d.range(1, 4.0, 9.0);
    let lag = d.range(2, 0.0, 1.5);
    let mut b = Builder::new(name, seed, duration_for(2.0 * s + lag));
    b.bearing = d.range(3, 0.0, 2.0 * PI);
    b.vehicle([-s, 0.0], [s, 0.0]);
    let (c, sn) = (angle.cos(), angle.sin());
    b.vehicle([-(s + lag) * c, -(s + lag) * sn], [s * c, s * sn]);
    b.build()
}

/// Two vehicles head on, 3 to 12 m apart, their tracks 0 to 1.5 m abreast.
fn head_on(d: &Draws, name: String, seed: u64) -> Result<Scenario, ScenarioError> {
    let gap = d.range(0, 3.0, 12.0);
    let offset = d.range(1, 0.0, 1.5);
    let mut b = Builder::new(name, seed, duration_for(gap + 10.0));
    b.bearing = d.range(2, 0.0, 2.0 * PI);
    b.vehicle([-gap / 2.0, 0.0], [gap / 2.0 + 5.0, 0.0]);
    b.vehicle([gap / 2.0, offset], [-gap / 2.0 - 5.0, offset]);
    b.build()
}

/// A vehicle catching up with an intruder at 2 to 4 m/s ahead of it, on a track 0 to 20 degrees off its own.
fn overtaking(d: &Draws, name: String, seed: u64) -> Result<Scenario, ScenarioError> {
    same_way(d, name, seed, (1.5, 4.0), (2.0, 4.0))
}

/// A vehicle caught up by an intruder at 6 to 8 m/s from behind, on a track 0 to 20 degrees off its own.
fn overtaken(d: &Draws, name: String, seed: u64) -> Result<Scenario, ScenarioError> {
    same_way(d, name, seed, (-5.0, -2.0), (6.0, 8.0))
}

/// A vehicle and an intruder flying the same way, the intruder `ahead` [m]
/// along the track (behind when negative) at `speed` [m/s], each drawn from its range.
fn same_way(
    d: &Draws,
    name: String,
    seed: u64,
    ahead: (f64, f64),
    speed: (f64, f64),
) -> Result<Scenario, ScenarioError> {
    let gap = d.range(0, ahead.0, ahead.1);
    let offset = d.range(1, -0.8, 0.8);
    let skew = d.range(2, -20.0, 20.0).to_radians();
    let speed = d.range(3, speed.0, speed.1);
    let mut b = Builder::new(name, seed, duration_for(20.0));
    b.bearing = d.range(4, 0.0, 2.0 * PI);
    b.vehicle([0.0, 0.0], [20.0, 0.0]);
    let from = [gap, offset];
    b.intruder(from, [from[0] + 30.0 * skew.cos(), from[1] + 30.0 * skew.sin()], speed);
    b.build()
}

/// A vehicle crossed by an intruder at 2 to 8 m/s from any bearing, timed to
/// meet near the vehicle's track, missing by up to 1.5 m.
fn intruder(d: &Draws, name: String, seed: u64) -> Result<Scenario, ScenarioError> {
    let v = Params::default().speed;
    let meet = d.range(0, -1.0, 1.0);
    let from = d.range(1, 0.0, 2.0 * PI);
    let speed = d.range(2, 2.0, 8.0);
    let miss = d.range(3, -1.5, 1.5);
    let (len, lead) = (8.0, 5.0);
    let t = (meet + len) / v;
    let mut b = Builder::new(name, seed, duration_for(2.0 * len));
    b.bearing = d.range(4, 0.0, 2.0 * PI);
    b.vehicle([-len, 0.0], [len, 0.0]);
    let (u, n) = ([from.cos(), from.sin()], [-from.sin(), from.cos()]);
    let at = |s: f64| [meet + u[0] * s + n[0] * miss, u[1] * s + n[1] * miss];
    b.intruder(at(speed * t), at(-speed * t - lead), speed);
    b.build()
}

/// A vehicle among 1 to 3 obstacles of 0.2 to 1.2 m near its track, crossed
/// half the time by a second vehicle.
fn obstacle(d: &Draws, name: String, seed: u64) -> Result<Scenario, ScenarioError> {
    let len = 8.0;
    let mut b = Builder::new(name, seed, duration_for(2.0 * len));
    b.bearing = d.range(0, 0.0, 2.0 * PI);
    b.vehicle([-len, 0.0], [len, 0.0]);
    for i in 0..d.int(1, 1, 3) as u64 {
        b.obstacle([d.range(10 + 3 * i, -4.0, 4.0), d.range(11 + 3 * i, -1.5, 1.5)], d.range(12 + 3 * i, 0.2, 1.2));
    }
    if d.u(2) < 0.5 {
        let a = d.range(3, 30.0, 150.0).to_radians();
        let s = len * d.range(4, 0.7, 1.0);
        b.vehicle([-s * a.cos(), -s * a.sin()], [s * a.cos(), s * a.sin()]);
    }
    b.build()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_case_is_valid_seeded_and_in_its_family() {
        let n = EVAL_SEEDS.end - EVAL_SEEDS.start;
        assert!(n >= 2000);
        for k in 0..n {
            let (family, s) = eval_case(k).unwrap_or_else(|e| panic!("case {k}: {e}"));
            assert_eq!(s.sim.seed, EVAL_SEEDS.start + k);
            assert_eq!(s.name, format!("eval-{family}-{k}"));
            assert_eq!(eval_case(k).unwrap().1, s, "the same case every time");
        }
    }
}
