//! Validation of a deserialized scenario: every error names the key, the value and what was expected.

use crate::model::geometry::{wrap_angle, Vec2};
use crate::model::params::Params;
use crate::model::scenario::schema::{
    default_intruder_id, heading_towards, intruder_id_base, Clock, Intruder, IntruderSpec, Link, LinkMode, Obstacle,
    Scenario, ScenarioError, ScenarioFile, Sim, Vehicle, VehicleSpec,
};
use std::collections::BTreeSet;

/// A scenario that runs but breaks a premise of Theorem 1 (docs/MODEL.md §4).
#[derive(Debug, Clone, PartialEq)]
pub struct Warning(pub String);

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

fn invalid(key: impl Into<String>, value: impl std::fmt::Display, expected: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid { key: key.into(), value: value.to_string(), expected: expected.into() }
}

fn positive(key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "must be a finite number greater than 0"))
    }
}

fn non_negative(key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "must be a finite number at least 0"))
    }
}

fn point(key: &str, p: [f64; 2]) -> Result<Vec2, ScenarioError> {
    if p.iter().all(|c| c.is_finite()) {
        Ok(Vec2::new(p[0], p[1]))
    } else {
        Err(invalid(key, format!("[{}, {}]", p[0], p[1]), "must be two finite coordinates [x, y]"))
    }
}

/// Checks the whole scenario and fills in resolved defaults (intruder ids and speeds).
/// The sections go in a fixed order (that of `Scenario`'s fields), so a scenario with several
/// errors always reports the same one.
pub(super) fn validate(s: &mut ScenarioFile) -> Result<Vec<Warning>, ScenarioError> {
    check_name(&s.name)?;
    check_sim(&s.sim)?;
    check_params(&s.params)?;
    check_link(&s.link, &s.sim)?;
    // Vehicles and intruders share one id space.
    let mut ids = BTreeSet::new();
    check_vehicles(&s.vehicles, s.params.goal_radius, &mut ids)?;
    check_obstacles(&s.obstacles)?;
    let base = intruder_id_base(s.vehicles.iter().map(|v| v.id));
    resolve_intruders(&mut s.intruders, &s.params, base, &mut ids)?;
    check_work(s)?;
    Ok(premise_warnings(&s.params))
}

/// The name names the run folder (`runs/<name>-...`): a plain file name, never a path.
fn check_name(name: &str) -> Result<(), ScenarioError> {
    if name.trim().is_empty() {
        return Err(invalid("name", format!("{name:?}"), "must not be empty"));
    }
    let plain = name.len() <= 100
        && !name.starts_with('.')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | ' '));
    if !plain {
        return Err(invalid(
            "name",
            format!("{name:?}"),
            "must be a plain file name: up to 100 of [A-Za-z0-9 _.-], not starting with '.'",
        ));
    }
    Ok(())
}

fn check_sim(sim: &Sim) -> Result<(), ScenarioError> {
    positive("sim.dt", sim.dt)?;
    positive("sim.duration", sim.duration)?;
    if sim.duration < sim.dt {
        return Err(invalid("sim.duration", sim.duration, format!("must be at least sim.dt ({})", sim.dt)));
    }
    if sim.seed > i64::MAX as u64 {
        return Err(invalid("sim.seed", sim.seed, "must fit a TOML integer (at most 2^63 - 1)"));
    }
    // As `Scenario::ticks` counts them.
    let ticks = (sim.duration / sim.dt - 1e-9).ceil();
    if ticks > MAX_TICKS as f64 {
        return Err(invalid(
            "sim.duration / sim.dt",
            format!("{:?} / {:?} = {ticks:e} ticks", sim.duration, sim.dt),
            format!("at most {MAX_TICKS:e} ticks a run; shorten sim.duration or raise sim.dt"),
        ));
    }
    non_negative("sim.turnaround", sim.turnaround)?;
    if sim.turnaround > MAX_TURNAROUND {
        return Err(invalid("sim.turnaround", sim.turnaround, format!("must be at most {MAX_TURNAROUND} s")));
    }
    Ok(())
}

/// The most ticks a run may fly: at `dt = 0.01` s, almost 28 hours of flight.
/// Beyond it one mistyped value (`sim.dt = 1e-300`) would write without end.
pub const MAX_TICKS: u64 = 10_000_000;

/// The most vehicle-ticks a run may fly (ticks × vehicles and intruders): about
/// 60 GB of `trajectory.csv`, half an hour of the simulator at its speed here.
pub const MAX_VEHICLE_TICKS: u64 = 1_000_000_000;

/// The work of a run, refused beyond [`MAX_VEHICLE_TICKS`].
fn check_work(s: &ScenarioFile) -> Result<(), ScenarioError> {
    let ticks = (s.sim.duration / s.sim.dt - 1e-9).ceil();
    let bodies = (s.vehicles.len() + s.intruders.len()) as f64;
    if ticks * bodies > MAX_VEHICLE_TICKS as f64 {
        return Err(invalid(
            "sim.duration / sim.dt × (vehicles + intruders)",
            format!("{ticks} ticks × {bodies} = {:e} vehicle-ticks", ticks * bodies),
            format!("at most {MAX_VEHICLE_TICKS:e} a run; shorten sim.duration, raise sim.dt or split the fleet"),
        ));
    }
    Ok(())
}

/// The longest modelled agent turnaround [s]: far beyond any tick, and well
/// inside the in-process lockstep phase timeout.
const MAX_TURNAROUND: f64 = 1.0;

fn check_params(p: &Params) -> Result<(), ScenarioError> {
    check_speeds(p)?;
    check_positive_params(p)?;
    check_cone_and_orca(p)?;
    check_radii_order(p)
}

fn check_speeds(p: &Params) -> Result<(), ScenarioError> {
    positive("params.speed", p.speed)?;
    positive("params.v_min", p.v_min)?;
    positive("params.v_max", p.v_max)?;
    if p.v_max < p.v_min {
        return Err(invalid("params.v_max", p.v_max, format!("must be at least params.v_min ({})", p.v_min)));
    }
    if p.speed < p.v_min || p.speed > p.v_max {
        return Err(invalid(
            "params.speed",
            p.speed,
            format!("must lie within [params.v_min, params.v_max] = [{}, {}]", p.v_min, p.v_max),
        ));
    }
    Ok(())
}

fn check_positive_params(p: &Params) -> Result<(), ScenarioError> {
    positive("params.omega_max", p.omega_max)?;
    positive("params.r_detect", p.r_detect)?;
    positive("params.r_conflict_in", p.r_conflict_in)?;
    positive("params.r_conflict_out", p.r_conflict_out)?;
    positive("params.r_safe", p.r_safe)?;
    positive("params.r_influence", p.r_influence)?;
    positive("params.wingspan", p.wingspan)?;
    positive("params.k_heading", p.k_heading)?;
    positive("params.goal_radius", p.goal_radius)?;
    positive("params.stale_after", p.stale_after)?;
    if p.horizon.is_nan() || p.horizon <= 0.0 {
        return Err(invalid("params.horizon", p.horizon, "must be greater than 0 (inf for no horizon)"));
    }
    Ok(())
}

fn check_cone_and_orca(p: &Params) -> Result<(), ScenarioError> {
    non_negative("params.cone_margin", p.cone_margin)?;
    positive("params.cone_lookahead", p.cone_lookahead)?;
    positive("params.cone_resolution", p.cone_resolution)?;
    // The fan has 2 omega_max T / resolution + 1 headings, each tested every tick.
    let fan = p.omega_max * p.cone_lookahead / p.cone_resolution;
    if fan > 100_000.0 {
        return Err(invalid(
            "params.cone_resolution",
            p.cone_resolution,
            format!(
                "must be at least omega_max * cone_lookahead / 100000 = {:.3e}: a finer fan is too slow to test every tick",
                p.omega_max * p.cone_lookahead / 100_000.0
            ),
        ));
    }
    non_negative("params.cone_switch_margin", p.cone_switch_margin)?;
    non_negative("params.cone_right_bias", p.cone_right_bias)?;
    non_negative("params.cone_delay_bound", p.cone_delay_bound)?;
    positive("params.orca_time_horizon", p.orca_time_horizon)
}

/// The radii nest `R_s < R_c^i <= R_c^o <= R_d`, with `R_c^a > R_s`; `R_c^o =
/// R_c^i` is the degenerate buffer of width zero (no hysteresis), which the
/// Fig. 6 rerun flies as "no buffer".
fn check_radii_order(p: &Params) -> Result<(), ScenarioError> {
    if p.r_conflict_out < p.r_conflict_in {
        return Err(invalid(
            "params.r_conflict_out",
            p.r_conflict_out,
            format!(
                "must be at least params.r_conflict_in ({}): the band between them is the conflict buffer (4.2), of width zero at equality",
                p.r_conflict_in
            ),
        ));
    }
    if p.r_safe >= p.r_conflict_in {
        return Err(invalid(
            "params.r_safe",
            p.r_safe,
            format!(
                "must be less than params.r_conflict_in ({}): the conflict region (4) lies between them",
                p.r_conflict_in
            ),
        ));
    }
    if p.r_influence <= p.r_safe {
        return Err(invalid(
            "params.r_influence",
            p.r_influence,
            format!("must be greater than params.r_safe ({}): (30) divides by R_c^a - R_s", p.r_safe),
        ));
    }
    if p.r_detect < p.r_conflict_out {
        return Err(invalid(
            "params.r_detect",
            p.r_detect,
            format!(
                "must be at least params.r_conflict_out ({}): a neighbour must stay detected until it leaves danger",
                p.r_conflict_out
            ),
        ));
    }
    Ok(())
}

fn check_link(l: &Link, sim: &Sim) -> Result<(), ScenarioError> {
    let clock = sim.clock;
    non_negative("link.delay", l.delay)?;
    non_negative("link.jitter", l.jitter)?;
    // A state delayed beyond the run is never delivered: such a delay is a mistake, not a link.
    if l.delay + l.jitter > sim.duration {
        return Err(invalid(
            "link.delay",
            l.delay,
            format!("with link.jitter ({}) must be at most sim.duration ({})", l.jitter, sim.duration),
        ));
    }
    if !(0.0..=1.0).contains(&l.loss) {
        return Err(invalid("link.loss", l.loss, "must be a probability in [0, 1]"));
    }
    if l.mode == LinkMode::Direct && clock != Clock::Realtime {
        return Err(invalid(
            "link.mode",
            "\"direct\"",
            "needs sim.clock = \"realtime\": a direct link has no world to hold ticks in step",
        ));
    }
    Ok(())
}

fn check_vehicles(vehicles: &[VehicleSpec], goal_radius: f64, ids: &mut BTreeSet<u32>) -> Result<(), ScenarioError> {
    if vehicles.is_empty() {
        return Err(invalid("vehicles", "[]", "at least one [[vehicles]] entry"));
    }
    for (i, v) in vehicles.iter().enumerate() {
        check_vehicle(i, v, goal_radius, ids)?;
    }
    Ok(())
}

fn check_vehicle(i: usize, v: &VehicleSpec, goal_radius: f64, ids: &mut BTreeSet<u32>) -> Result<(), ScenarioError> {
    let key = |k: &str| format!("vehicles[{i}].{k}");
    if !ids.insert(v.id) {
        return Err(invalid(key("id"), v.id, "must be unique among vehicles and intruders"));
    }
    let start = point(&key("start"), v.start)?;
    let first = vehicle_route(i, v)?[0];
    if (first - start).norm() <= goal_radius {
        let k = if v.goal.is_some() { key("goal") } else { format!("vehicles[{i}].waypoints[0]") };
        return Err(invalid(
            k,
            format!("[{}, {}]", first.x, first.y),
            format!("must be farther than params.goal_radius ({goal_radius}) from start [{}, {}]", start.x, start.y),
        ));
    }
    if let Some(h) = v.heading {
        if !h.is_finite() {
            return Err(invalid(key("heading"), h, "must be a finite angle in radians"));
        }
    }
    Ok(())
}

/// Vehicle `i`'s route, every point checked: its goal, or its waypoints (never empty).
fn vehicle_route(i: usize, v: &VehicleSpec) -> Result<Vec<Vec2>, ScenarioError> {
    let key = |k: &str| format!("vehicles[{i}].{k}");
    match (&v.goal, &v.waypoints) {
        (Some(_), Some(_)) => Err(invalid(key("waypoints"), "[...]", "give either goal or waypoints, not both")),
        (None, None) => Err(ScenarioError::Schema {
            key: key("goal"),
            message: "required key is missing (or give waypoints)".into(),
        }),
        (Some(g), None) => Ok(vec![point(&key("goal"), *g)?]),
        (None, Some(w)) => {
            if w.is_empty() {
                return Err(invalid(key("waypoints"), "[]", "at least one waypoint"));
            }
            let mut out = Vec::new();
            for (k, p) in w.iter().enumerate() {
                out.push(point(&format!("vehicles[{i}].waypoints[{k}]"), *p)?);
            }
            Ok(out)
        }
    }
}

fn check_obstacles(obstacles: &[Obstacle]) -> Result<(), ScenarioError> {
    for (i, o) in obstacles.iter().enumerate() {
        point(&format!("obstacles[{i}].center"), o.center)?;
        non_negative(&format!("obstacles[{i}].radius"), o.radius)?;
    }
    Ok(())
}

/// Checks the intruders, filling in each default id (`base + index`) and
/// speed before checking it.
fn resolve_intruders(
    intruders: &mut [IntruderSpec],
    p: &Params,
    base: Option<u32>,
    ids: &mut BTreeSet<u32>,
) -> Result<(), ScenarioError> {
    for (i, t) in intruders.iter_mut().enumerate() {
        let key = |k: &str| format!("intruders[{i}].{k}");
        let Some(id) = t.id.or(default_intruder_id(base, i)) else {
            return Err(invalid(key("id"), "(default)", "no default id is left after the vehicles' ids: give one"));
        };
        t.id = Some(id);
        if !ids.insert(id) {
            return Err(invalid(key("id"), id, "must be unique among vehicles and intruders"));
        }
        let start = point(&key("start"), t.start)?;
        let goal = point(&key("goal"), t.goal)?;
        if (goal - start).norm() <= p.goal_radius {
            return Err(invalid(
                key("goal"),
                format!("[{}, {}]", goal.x, goal.y),
                "must differ from start by more than params.goal_radius",
            ));
        }
        let speed = *t.speed.get_or_insert(p.speed);
        positive(&key("speed"), speed)?;
    }
    Ok(())
}

/// Premises of Theorem 1 a runnable scenario may break: warned about, not refused.
fn premise_warnings(p: &Params) -> Vec<Warning> {
    let mut warnings = Vec::new();
    let r_min = p.v_max / p.omega_max;
    if p.r_safe < r_min {
        warnings.push(Warning(format!(
            "Theorem 1 premise 2) fails: params.r_safe = {} is below the minimum turning radius v_max / omega_max = {} / {} = {:.4}; the maneuver (23) is not guaranteed",
            p.r_safe, p.v_max, p.omega_max, r_min
        )));
    }
    warnings
}

/// The validated file with every default resolved: routes, headings, intruder ids and speeds.
pub(super) fn resolve(file: ScenarioFile) -> Scenario {
    let vec2 = |p: [f64; 2]| Vec2::new(p[0], p[1]);
    let vehicles = file
        .vehicles
        .iter()
        .map(|v| {
            let route: Vec<Vec2> = match (&v.waypoints, &v.goal) {
                (Some(w), _) => w.iter().map(|p| vec2(*p)).collect(),
                (None, Some(g)) => vec![vec2(*g)],
                (None, None) => unreachable!("validation requires a goal or waypoints"),
            };
            let start = vec2(v.start);
            let heading = v.heading.map_or_else(|| heading_towards(start, route[0]), wrap_angle);
            Vehicle { id: v.id, start, route, heading }
        })
        .collect();
    let intruders = file
        .intruders
        .iter()
        .map(|t| Intruder {
            id: t.id.expect("validation gives every intruder its id"),
            start: vec2(t.start),
            goal: vec2(t.goal),
            speed: t.speed.unwrap_or(file.params.speed),
        })
        .collect();
    Scenario {
        name: file.name,
        sim: file.sim,
        params: file.params,
        link: file.link,
        vehicles,
        obstacles: file.obstacles,
        intruders,
    }
}
