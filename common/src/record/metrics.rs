//! The paper's metrics, shortest distance (32) and safety value (33), and the
//! per-run and per-vehicle statistics of docs/MODEL.md §6, accumulated tick by tick.

use crate::model::by_id::position_by_id;
use crate::model::geometry::Vec2;
use crate::model::modes::{Mode, Other};
use crate::model::scenario::Obstacle;
use crate::model::spatial::{Grid, PairSearch};
use serde::Serialize;
use std::collections::BTreeSet;

/// One vehicle present at a tick, as the metrics see it.
#[derive(Debug, Clone, Copy)]
pub struct Present {
    pub id: u32,
    pub p: Vec2,
    pub v: Vec2,
}

/// (32) and (33) for one vehicle at one tick.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    pub tick: u64,
    pub t: f64,
    pub id: u32,
    /// `d_tsd = min(d_so, d_do)` (32) [m]; infinite when nothing else is there.
    pub d_tsd: f64,
    /// `eta_sf = d_tsd / |V_i - V_ob|` (33) [s]; infinite at zero relative speed.
    pub eta_sf: f64,
    pub nearest: Option<Other>,
}

/// (33) with its edge cases: infinite, never NaN, when the relative speed is zero.
pub fn safety_value(d_tsd: f64, relative_speed: f64) -> f64 {
    if relative_speed > 0.0 {
        d_tsd / relative_speed
    } else {
        f64::INFINITY
    }
}

/// (32)–(33) for every vehicle present at one tick, every pair compared.
pub fn samples(tick: u64, t: f64, present: &[Present], obstacles: &[Obstacle]) -> Vec<Sample> {
    samples_with(tick, t, present, obstacles, None, &mut Vec::new())
}

/// (32)–(33); with a grid over `present`, the nearest vehicle is found by an
/// expanding search instead of by all pairs (the same one, ties included),
/// and `nearest_vehicle` filled with each vehicle's distance to its nearest
/// vehicle (infinite when none).
fn samples_with(
    tick: u64,
    t: f64,
    present: &[Present],
    obstacles: &[Obstacle],
    grid: Option<&Grid>,
    nearest_vehicle: &mut Vec<f64>,
) -> Vec<Sample> {
    nearest_vehicle.clear();
    present
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let mut best = (f64::INFINITY, None, Vec2::zeros());
            for (k, o) in obstacles.iter().enumerate() {
                let d = (a.p - o.center()).norm() - o.radius;
                if d < best.0 {
                    best = (d, Some(Other::Obstacle(k as u32)), Vec2::zeros());
                }
            }
            match grid {
                Some(g) => {
                    let found = g.nearest(a.p, i, |j| (a.p - present[j].p).norm());
                    nearest_vehicle.push(found.map_or(f64::INFINITY, |(_, d)| d));
                    if let Some((j, d)) = found {
                        if d < best.0 {
                            best = (d, Some(Other::Vehicle(present[j].id)), present[j].v);
                        }
                    }
                }
                None => {
                    for b in present {
                        if b.id != a.id {
                            let d = (a.p - b.p).norm();
                            if d < best.0 {
                                best = (d, Some(Other::Vehicle(b.id)), b.v);
                            }
                        }
                    }
                }
            }
            let (d_tsd, nearest, v_ob) = best;
            let eta_sf = if nearest.is_some() { safety_value(d_tsd, (a.v - v_ob).norm()) } else { f64::INFINITY };
            Sample { tick, t, id: a.id, d_tsd, eta_sf, nearest }
        })
        .collect()
}

/// Per-vehicle statistics (docs/MODEL.md §6).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleStats {
    pub id: u32,
    pub cooperative: bool,
    pub min_d_tsd: f64,
    pub min_eta_sf: f64,
    pub los_events: u32,
    /// Total time in loss of separation, over all its pairs [s].
    pub los_time: f64,
    pub collisions: u32,
    pub mode_switches: u32,
    pub arrived: bool,
    pub time_to_goal: Option<f64>,
    /// Flown path length over straight-line route length.
    pub path_ratio: f64,
    /// `integral |omega| dt` [rad].
    pub control_effort: f64,
    #[serde(skip)]
    pub path_length: f64,
    #[serde(skip)]
    pub route_length: f64,
    #[serde(skip)]
    pub last_mode: Option<Mode>,
}

/// An unordered pair for LoS bookkeeping: two vehicles (smaller id first) or a vehicle and an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Pair(pub u32, pub Other);

/// A threshold crossing of a pair this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Crossing {
    LosStart { pair: Pair, distance: f64 },
    LosEnd { pair: Pair, distance: f64 },
    Collision { pair: Pair, distance: f64 },
}

/// Accumulates the metrics of a run.
#[derive(Debug, Clone)]
pub struct Metrics {
    r_safe: f64,
    wingspan: f64,
    dt: f64,
    /// Every vehicle's statistics, sorted by id (see [`Metrics::vehicle`]).
    vehicles: Vec<VehicleStats>,
    in_los: BTreeSet<Pair>,
    in_collision: BTreeSet<Pair>,
    /// Entries into `d < R_s`, each pair counted once.
    pub los_events: u32,
    /// The entries of pairs with a cooperative vehicle in them: the only ones
    /// an avoidance law can answer for (an intruder meeting an obstacle or
    /// another intruder flies no law of ours).
    pub cooperative_los_events: u32,
    pub collisions: u32,
    /// Minimum over the run of every vehicle's `d_tsd`: vehicle pairs and obstacle surfaces [m].
    pub min_separation: f64,
    /// Minimum centre distance between two vehicles [m].
    pub min_vehicle_separation: f64,
    search: PairSearch,
}

impl Metrics {
    /// `vehicles`: `(id, cooperative, route length)` of every vehicle and intruder.
    pub fn new(r_safe: f64, wingspan: f64, dt: f64, vehicles: &[(u32, bool, f64)]) -> Self {
        let mut vehicles: Vec<VehicleStats> = vehicles
            .iter()
            .map(|&(id, cooperative, route_length)| VehicleStats {
                id,
                cooperative,
                min_d_tsd: f64::INFINITY,
                min_eta_sf: f64::INFINITY,
                los_events: 0,
                los_time: 0.0,
                collisions: 0,
                mode_switches: 0,
                arrived: false,
                time_to_goal: None,
                path_ratio: 0.0,
                control_effort: 0.0,
                path_length: 0.0,
                route_length,
                last_mode: None,
            })
            .collect();
        // By id, each id once (the last given, as a map would keep it).
        vehicles.reverse();
        vehicles.sort_by_key(|v| v.id);
        vehicles.dedup_by_key(|v| v.id);
        Metrics {
            r_safe,
            wingspan,
            dt,
            vehicles,
            in_los: BTreeSet::new(),
            in_collision: BTreeSet::new(),
            los_events: 0,
            cooperative_los_events: 0,
            collisions: 0,
            min_separation: f64::INFINITY,
            min_vehicle_separation: f64::INFINITY,
            search: PairSearch::default(),
        }
    }

    /// These metrics, finding pairs with `search` (the grid by default).
    pub fn searching(mut self, search: PairSearch) -> Self {
        self.search = search;
        self
    }

    /// Observes one tick: the present vehicles and their modes. Returns the
    /// samples (32)–(33) and the LoS and collision crossings of this tick.
    pub fn observe(
        &mut self,
        tick: u64,
        t: f64,
        present: &[Present],
        modes: &[Mode],
        obstacles: &[Obstacle],
    ) -> (Vec<Sample>, Vec<Crossing>) {
        // The grid needs the vehicles by id, as the world lists them; any other order is scored by all pairs.
        let by_id = present.windows(2).all(|w| w[0].id < w[1].id);
        let grid = (self.search == PairSearch::Grid && by_id).then(|| {
            let reach = self.r_safe.max(self.wingspan);
            Grid::new(present.iter().map(|a| a.p).collect(), reach)
        });
        let mut nearest_vehicle = Vec::with_capacity(present.len());
        let samples = samples_with(tick, t, present, obstacles, grid.as_ref(), &mut nearest_vehicle);
        self.min_vehicle_separation = nearest_vehicle.iter().fold(self.min_vehicle_separation, |m, &d| m.min(d));
        self.score_samples(&samples, modes);
        let distances = match &grid {
            Some(g) => self.near_distances(present, obstacles, g, &nearest_vehicle),
            None => self.all_distances(present, obstacles),
        };
        let crossings = self.cross(distances);
        (samples, crossings)
    }

    /// Each vehicle's minima of (32) and (33) and its mode switches, from this tick's samples.
    fn score_samples(&mut self, samples: &[Sample], modes: &[Mode]) {
        for (s, mode) in samples.iter().zip(modes) {
            let v = vehicle_mut(&mut self.vehicles, s.id).expect("every present vehicle is registered");
            v.min_d_tsd = v.min_d_tsd.min(s.d_tsd);
            v.min_eta_sf = v.min_eta_sf.min(s.eta_sf);
            if v.last_mode.is_some_and(|m| m != *mode) {
                v.mode_switches += 1;
            }
            v.last_mode = Some(*mode);
            self.min_separation = self.min_separation.min(s.d_tsd);
        }
    }

    /// The pairs' entries into and exits from `d < R_s` and collisions this
    /// tick, counted, from the distances of the pairs near enough to matter.
    fn cross(&mut self, distances: impl IntoIterator<Item = (Pair, f64)>) -> Vec<Crossing> {
        let mut crossings = Vec::new();
        let mut now_los = BTreeSet::new();
        let mut now_collision = BTreeSet::new();
        for (pair, d) in distances {
            if d < self.r_safe {
                now_los.insert(pair);
                if !self.in_los.contains(&pair) {
                    self.los_events += 1;
                    self.cooperative_los_events += self.has_cooperative(pair) as u32;
                    self.each_vehicle(pair, |v| v.los_events += 1);
                    crossings.push(Crossing::LosStart { pair, distance: d });
                }
                let dt = self.dt;
                self.each_vehicle(pair, |v| v.los_time += dt);
            } else if self.in_los.contains(&pair) {
                crossings.push(Crossing::LosEnd { pair, distance: d });
            }
            if d < self.wingspan {
                now_collision.insert(pair);
                if !self.in_collision.contains(&pair) {
                    self.collisions += 1;
                    self.each_vehicle(pair, |v| v.collisions += 1);
                    crossings.push(Crossing::Collision { pair, distance: d });
                }
            }
        }
        self.in_los = now_los;
        self.in_collision = now_collision;
        crossings
    }

    /// Does the pair include a cooperative vehicle (one flying an avoidance law)?
    fn has_cooperative(&self, pair: Pair) -> bool {
        let coop = |id: u32| self.vehicle(id).is_some_and(|v| v.cooperative);
        coop(pair.0) || matches!(pair.1, Other::Vehicle(b) if coop(b))
    }

    /// Pair distances, each pair once, in the order (by first vehicle, then
    /// second vehicle, then obstacles) that orders the crossings.
    fn all_distances(&mut self, present: &[Present], obstacles: &[Obstacle]) -> Vec<(Pair, f64)> {
        let mut distances = Vec::new();
        for (i, a) in present.iter().enumerate() {
            for b in &present[i + 1..] {
                let (lo, hi) = if a.id < b.id { (a.id, b.id) } else { (b.id, a.id) };
                let d = (a.p - b.p).norm();
                self.min_vehicle_separation = self.min_vehicle_separation.min(d);
                distances.push((Pair(lo, Other::Vehicle(hi)), d));
            }
            push_obstacles(&mut distances, a, obstacles);
        }
        distances
    }

    /// The pair distances that can cross a threshold, in the order of
    /// [`Metrics::all_distances`]: pairs the grid puts within `R_s` or the
    /// wingspan, and pairs in LoS last tick (which may end it now). Every
    /// other pair is beyond both thresholds and out of LoS: nothing to count.
    /// (The closest pair is a vehicle's nearest, taken from the samples.) A
    /// vehicle whose nearest vehicle (`nearest_vehicle`) is beyond both
    /// thresholds has no pair within them: the grid is not asked.
    fn near_distances(
        &mut self,
        present: &[Present],
        obstacles: &[Obstacle],
        grid: &Grid,
        nearest_vehicle: &[f64],
    ) -> Vec<(Pair, f64)> {
        let reach = self.r_safe.max(self.wingspan);
        let (mut near, mut distances) = (Vec::new(), Vec::new());
        for (i, a) in present.iter().enumerate() {
            if nearest_vehicle[i] < reach {
                grid.near(a.p, reach, &mut near);
            } else {
                near.clear();
            }
            let partners = self.in_los.range(Pair(a.id, Other::Vehicle(0))..=Pair(a.id, Other::Vehicle(u32::MAX)));
            near.extend(partners.filter_map(|p| match p.1 {
                Other::Vehicle(b) => position_by_id(present, b, |x| x.id).map(|j| j as u32),
                Other::Obstacle(_) => None,
            }));
            near.sort_unstable();
            near.dedup();
            for &j in near.iter().filter(|&&j| j as usize > i) {
                let b = &present[j as usize];
                distances.push((Pair(a.id, Other::Vehicle(b.id)), (a.p - b.p).norm()));
            }
            push_obstacles(&mut distances, a, obstacles);
        }
        distances
    }

    fn each_vehicle(&mut self, pair: Pair, mut f: impl FnMut(&mut VehicleStats)) {
        if let Some(v) = vehicle_mut(&mut self.vehicles, pair.0) {
            f(v);
        }
        if let Other::Vehicle(b) = pair.1 {
            if let Some(v) = vehicle_mut(&mut self.vehicles, b) {
                f(v);
            }
        }
    }

    /// Every vehicle's statistics, by id.
    pub fn vehicles(&self) -> &[VehicleStats] {
        &self.vehicles
    }

    /// The statistics of vehicle `id`.
    pub fn vehicle(&self, id: u32) -> Option<&VehicleStats> {
        position_by_id(&self.vehicles, id, |v| v.id).map(|k| &self.vehicles[k])
    }

    /// Adds one tick of flight: the distance flown and `|omega| dt`.
    pub fn flown(&mut self, id: u32, distance: f64, omega: f64) {
        if let Some(v) = vehicle_mut(&mut self.vehicles, id) {
            v.path_length += distance;
            v.control_effort += omega.abs() * self.dt;
        }
    }

    pub fn arrived(&mut self, id: u32, t: f64) {
        if let Some(v) = vehicle_mut(&mut self.vehicles, id) {
            v.arrived = true;
            v.time_to_goal = Some(t);
        }
    }

    /// Final per-vehicle statistics, path ratios filled in. An arrived
    /// vehicle's straight-line reference stops at the goal circle
    /// (`route length - goal_radius`), where its flight ended.
    pub fn finish(&mut self, goal_radius: f64) {
        for v in &mut self.vehicles {
            let reference = if v.arrived { v.route_length - goal_radius } else { v.route_length };
            v.path_ratio = if reference > 0.0 { v.path_length / reference } else { 0.0 };
        }
    }
}

fn push_obstacles(distances: &mut Vec<(Pair, f64)>, a: &Present, obstacles: &[Obstacle]) {
    for (k, o) in obstacles.iter().enumerate() {
        distances.push((Pair(a.id, Other::Obstacle(k as u32)), (a.p - o.center()).norm() - o.radius));
    }
}

/// The statistics of vehicle `id` in `vehicles` (sorted by id), to update.
fn vehicle_mut(vehicles: &mut [VehicleStats], id: u32) -> Option<&mut VehicleStats> {
    position_by_id(vehicles, id, |v| v.id).map(move |k| &mut vehicles[k])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn present(id: u32, x: f64, y: f64, vx: f64, vy: f64) -> Present {
        Present { id, p: Vec2::new(x, y), v: Vec2::new(vx, vy) }
    }

    #[test]
    fn hand_computed_shortest_distance_and_safety_value() {
        // Vehicle 0 at origin moving +x at 5; vehicle 1 at (3,4) moving -x at 5;
        // obstacle at (0, 2) radius 0.5: surface distance 1.5 < 5.
        let obs = [Obstacle { center: [0.0, 2.0], radius: 0.5 }];
        let s = samples(0, 0.0, &[present(0, 0.0, 0.0, 5.0, 0.0), present(1, 3.0, 4.0, -5.0, 0.0)], &obs);
        assert_eq!(s[0].d_tsd, 1.5);
        assert_eq!(s[0].nearest, Some(Other::Obstacle(0)));
        assert_eq!(s[0].eta_sf, 1.5 / 5.0); // static obstacle: |V_i - 0| = 5
                                            // Vehicle 1: obstacle surface at sqrt(9+4) - 0.5 = 3.1055; vehicle 0 at 5.
        assert!((s[1].d_tsd - (13f64.sqrt() - 0.5)).abs() < 1e-12);
        // Without the obstacle, 0 and 1 are 5 apart with relative speed 10.
        let s = samples(0, 0.0, &[present(0, 0.0, 0.0, 5.0, 0.0), present(1, 3.0, 4.0, -5.0, 0.0)], &[]);
        assert_eq!(s[0].d_tsd, 5.0);
        assert_eq!(s[0].eta_sf, 0.5);
    }

    #[test]
    fn zero_relative_speed_is_infinite_never_nan() {
        let s = samples(0, 0.0, &[present(0, 0.0, 0.0, 5.0, 0.0), present(1, 0.0, 2.0, 5.0, 0.0)], &[]);
        assert_eq!(s[0].d_tsd, 2.0);
        assert!(s[0].eta_sf.is_infinite() && s[0].eta_sf > 0.0);
        assert_eq!(safety_value(0.0, 0.0), f64::INFINITY);
        let alone = samples(0, 0.0, &[present(0, 0.0, 0.0, 5.0, 0.0)], &[]);
        assert!(alone[0].d_tsd.is_infinite() && alone[0].eta_sf.is_infinite());
    }

    #[test]
    fn los_entries_are_counted_once_per_entry() {
        let mut m = Metrics::new(1.0, 0.4, 0.1, &[(0, true, 10.0), (1, true, 10.0)]);
        let modes = [Mode::Safe, Mode::Safe];
        let mut all = Vec::new();
        for (k, d) in [2.0, 0.9, 0.8, 0.3, 1.1, 0.95, 2.0].iter().enumerate() {
            let (_, c) = m.observe(
                k as u64,
                k as f64 * 0.1,
                &[present(0, 0.0, 0.0, 1.0, 0.0), present(1, *d, 0.0, 0.0, 0.0)],
                &modes,
                &[],
            );
            all.extend(c);
        }
        assert_eq!(m.los_events, 2);
        assert_eq!(m.collisions, 1);
        assert_eq!(m.vehicle(0).unwrap().los_events, 2);
        assert!((m.vehicle(1).unwrap().los_time - 0.4).abs() < 1e-12);
        assert_eq!(m.min_vehicle_separation, 0.3);
        assert_eq!(all.iter().filter(|c| matches!(c, Crossing::LosEnd { .. })).count(), 2);
        assert_eq!(m.cooperative_los_events, 2);
    }

    #[test]
    fn an_intruder_meeting_an_obstacle_or_an_intruder_is_not_a_cooperative_loss() {
        // 0 is cooperative, 1 and 2 are intruders; the obstacle sits on 1's track.
        let obs = [Obstacle { center: [10.0, 0.0], radius: 0.5 }];
        let mut m = Metrics::new(1.0, 0.4, 0.1, &[(0, true, 10.0), (1, false, 10.0), (2, false, 10.0)]);
        let modes = [Mode::Safe; 3];
        // Intruder 1 flies through the obstacle, intruder 2 through intruder 1; 0 is far away.
        for x in [8.0, 9.5, 10.0, 12.0] {
            m.observe(
                0,
                0.0,
                &[present(0, -50.0, 0.0, 1.0, 0.0), present(1, x, 0.0, 1.0, 0.0), present(2, x, 0.5, 1.0, 0.0)],
                &modes,
                &obs,
            );
        }
        assert!(m.los_events >= 2, "{}", m.los_events);
        assert_eq!(m.cooperative_los_events, 0);
        // The cooperative vehicle meeting the obstacle counts.
        m.observe(
            1,
            0.1,
            &[present(0, 10.0, 0.8, 1.0, 0.0), present(1, 30.0, 0.0, 1.0, 0.0), present(2, 60.0, 0.0, 1.0, 0.0)],
            &modes,
            &obs,
        );
        assert_eq!(m.cooperative_los_events, 1);
    }
}
