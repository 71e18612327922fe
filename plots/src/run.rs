//! The three plots of one run: trajectories, shortest distance, safety value.

use crate::error::PlotError;
use crate::figure::{
    color, create_dir, draw_legend, draw_mesh, draw_polyline, err, layout, padded, short, write_both, Curve, Drawn,
    Figure, HLine, LegendEntry, LineFigure, Stroke, Swatch, Target, MARGIN, X_LABEL_AREA, Y_LABEL_AREA,
};
use crate::fleet::{fleet_curves, nearest_rank, Ink, FLEET_VIEW_ABOVE};
use crate::segments::time_segments;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use uavca_common::record::metrics::Sample;
use uavca_common::record::rows::TrajectoryRow;
use uavca_common::Scenario;

/// Writes `trajectories.{png,svg}`, `distance.{png,svg}` and `safety.{png,svg}`
/// into `dir` (created if missing); returns the paths written. `stride`: the
/// ticks between kept samples of a thinned run (1 for every tick); a longer
/// gap breaks a curve.
pub fn plot_run(
    dir: &Path,
    scenario: &Scenario,
    rows: &[TrajectoryRow],
    samples: &[Sample],
    stride: u64,
    policy_label: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    create_dir(dir, dir)?;
    let vehicles = Vehicles::new(scenario, rows, samples);
    let head = format!("{} · policy {}", scenario.name, policy_label);
    let mut written = write_both(&dir.join("trajectories"), &trajectories(&head, scenario, &vehicles, rows, samples))?;
    written.extend(write_both(&dir.join("distance"), &distance(&head, scenario, &vehicles, samples, stride))?);
    written.extend(write_both(&dir.join("safety"), &safety(&head, &vehicles, samples, stride))?);
    Ok(written)
}

/// Every vehicle of the run, cooperative ones first in scenario order, then
/// the intruders, then any other id the records hold; each with its colour.
struct Vehicles {
    list: Vec<Vehicle>,
}

struct Vehicle {
    id: u32,
    intruder: bool,
    color: RGBColor,
}

impl Vehicle {
    fn label(&self) -> String {
        if self.intruder {
            format!("intruder {}", self.id)
        } else {
            format!("UAV {}", self.id)
        }
    }

    fn stroke(&self) -> Stroke {
        if self.intruder {
            Stroke::Dashed
        } else {
            Stroke::Solid
        }
    }
}

impl Vehicles {
    fn new(scenario: &Scenario, rows: &[TrajectoryRow], samples: &[Sample]) -> Self {
        let mut ids: Vec<u32> = scenario.vehicle_ids();
        ids.extend(scenario.intruders.iter().map(|t| t.id));
        let mut extra: Vec<u32> = rows.iter().map(|r| r.id).chain(samples.iter().map(|s| s.id)).collect();
        extra.sort_unstable();
        extra.dedup();
        for id in extra {
            if !ids.contains(&id) {
                ids.push(id);
            }
        }
        let list = ids
            .into_iter()
            .enumerate()
            .map(|(k, id)| Vehicle { id, intruder: scenario.is_intruder(id), color: color(k) })
            .collect();
        Vehicles { list }
    }
}

/// The samples of each vehicle, in tick order.
fn samples_by_id(samples: &[Sample]) -> BTreeMap<u32, Vec<&Sample>> {
    let mut by: BTreeMap<u32, Vec<&Sample>> = BTreeMap::new();
    for s in samples {
        by.entry(s.id).or_default().push(s);
    }
    for v in by.values_mut() {
        v.sort_by_key(|s| s.tick);
    }
    by
}

/// Each vehicle's sample of smallest `d_tsd` (the first such tick), in one
/// pass over the samples: a search per vehicle would cost N × samples.
fn least_d_tsd(samples: &[Sample]) -> BTreeMap<u32, &Sample> {
    let mut best: BTreeMap<u32, &Sample> = BTreeMap::new();
    for s in samples.iter().filter(|s| s.d_tsd.is_finite()) {
        let e = best.entry(s.id).or_insert(s);
        if s.d_tsd.total_cmp(&e.d_tsd).then(s.tick.cmp(&e.tick)).is_lt() {
            *e = s;
        }
    }
    best
}

/// Where a vehicle was at its sample `best` (its rows `own` sorted by tick), and that `d_tsd`.
fn closest_approach(own: &[&TrajectoryRow], best: Option<&&Sample>) -> Option<((f64, f64), f64)> {
    let best = best?;
    let i = own.partition_point(|r| r.tick < best.tick);
    own.get(i).filter(|r| r.tick == best.tick).map(|r| ((r.kin.x, r.kin.y), best.d_tsd))
}

fn time_range(samples: &[Sample], scenario_duration: f64) -> (f64, f64) {
    let t_max = samples.iter().map(|s| s.t).filter(|t| t.is_finite()).fold(0.0f64, f64::max);
    let t_max = if t_max > 0.0 { t_max } else { scenario_duration };
    if t_max > 0.0 {
        (0.0, t_max)
    } else {
        (0.0, 1.0)
    }
}

/// A line per vehicle, or for a large fleet its spread per tick.
fn time_curves(
    vehicles: &Vehicles,
    samples: &[Sample],
    stride: u64,
    value: impl Fn(&Sample) -> f64 + Copy,
) -> Vec<Curve> {
    if vehicles.list.len() > FLEET_VIEW_ABOVE {
        return fleet_curves(samples, stride, value);
    }
    let by = samples_by_id(samples);
    vehicles
        .list
        .iter()
        .filter_map(|v| {
            let s = by.get(&v.id)?;
            Some(Curve {
                label: v.label(),
                color: v.color,
                stroke: v.stroke(),
                width: 2,
                segments: time_segments(s.iter().map(|s| (s.tick, s.t, value(s))), stride),
                markers: false,
                errors: Vec::new(),
            })
        })
        .collect()
}

/// Fig. 6/8: `d_tsd` over time, with `R_s` and the wingspan.
fn distance(head: &str, scenario: &Scenario, vehicles: &Vehicles, samples: &[Sample], stride: u64) -> LineFigure {
    let p = &scenario.params;
    let curves = time_curves(vehicles, samples, stride, |s| s.d_tsd);
    let finite = drawn_values(&curves);
    let (lo, hi) = finite.into_iter().fold((0.0f64, p.r_safe.max(p.wingspan)), |(lo, hi), d| (lo.min(d), hi.max(d)));
    let y_range = (if lo < 0.0 { lo - 0.05 * (hi - lo) } else { 0.0 }, hi + 0.05 * (hi - lo));
    LineFigure {
        title: format!("{head} · shortest distance"),
        x_label: "t [s]".into(),
        y_label: "shortest distance d_tsd [m]".into(),
        x_range: time_range(samples, scenario.sim.duration),
        y_range,
        curves,
        notes: fleet_note(vehicles),
        hlines: vec![
            HLine { label: format!("R_s = {} m", p.r_safe), y: p.r_safe, color: BLACK, stroke: Stroke::Dashed },
            HLine {
                label: format!("wingspan = {} m", p.wingspan),
                y: p.wingspan,
                color: RGBColor(200, 0, 0),
                stroke: Stroke::Dotted,
            },
        ],
    }
}

/// Every value the curves draw (finite: the segments hold no other), which
/// the axes are fitted to.
fn drawn_values(curves: &[Curve]) -> Vec<f64> {
    curves.iter().flat_map(|c| c.segments.iter().flatten().map(|&(_, y)| y)).collect()
}

/// Says what a fleet view's curves are.
fn fleet_note(vehicles: &Vehicles) -> Vec<String> {
    let n = vehicles.list.len();
    if n > FLEET_VIEW_ABOVE {
        vec![format!("{n} vehicles:\nthe fleet's spread\nat each tick")]
    } else {
        Vec::new()
    }
}

/// The top of the safety plot's y axis. `eta_sf` grows without bound as two
/// vehicles fly parallel (relative speed near zero), and those spikes, often
/// more than 5 % of the samples (paper-5.2), would flatten the rest: so the
/// axis stops at `min(max, 1.5 p95, 4 p75)` of the finite values.
fn safety_cap(values: &mut [f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let q = |p: f64| nearest_rank(values, p);
    let (max, p95, p75) = (q(1.0), q(0.95), q(0.75));
    Some(if p75 > 0.0 { max.min(1.5 * p95).min(4.0 * p75) } else { max })
}

/// `eta_sf` over time.
fn safety(head: &str, vehicles: &Vehicles, samples: &[Sample], stride: u64) -> LineFigure {
    let curves = time_curves(vehicles, samples, stride, |s| s.eta_sf);
    let mut values = drawn_values(&curves);
    let lo = values.iter().copied().fold(0.0f64, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let cap = safety_cap(&mut values).filter(|c| *c > lo).unwrap_or(lo + 1.0);
    let span = cap - lo;
    let y_range = (if lo < 0.0 { lo - 0.05 * span } else { 0.0 }, cap + 0.05 * span);
    let mut notes = fleet_note(vehicles);
    if max > y_range.1 {
        notes.push(format!("cut off above {} s\n(max {} s)", short(y_range.1), short(max)));
    }
    LineFigure {
        title: format!("{head} · safety value"),
        x_label: "t [s]".into(),
        y_label: "safety value η_sf [s]".into(),
        x_range: time_range(samples, 0.0),
        y_range,
        curves,
        hlines: Vec::new(),
        notes,
    }
}

/// One vehicle's track and markers.
struct Track {
    label: String,
    color: RGBColor,
    stroke: Stroke,
    points: Vec<(f64, f64)>,
    start: Option<(f64, f64)>,
    /// Waypoints in order, the last one the goal.
    route: Vec<(f64, f64)>,
    /// Where and how close its closest approach was.
    closest: Option<((f64, f64), f64)>,
}

/// Fig. 5/7: the tracks on equal axes.
struct Trajectories {
    title: String,
    tracks: Vec<Track>,
    obstacles: Vec<((f64, f64), f64)>,
    r_safe: f64,
}

fn trajectories(
    head: &str,
    scenario: &Scenario,
    vehicles: &Vehicles,
    rows: &[TrajectoryRow],
    samples: &[Sample],
) -> Trajectories {
    let mut by: BTreeMap<u32, Vec<&TrajectoryRow>> = BTreeMap::new();
    for r in rows {
        by.entry(r.id).or_default().push(r);
    }
    let least = least_d_tsd(samples);
    let tracks = vehicles
        .list
        .iter()
        .map(|v| {
            let mut own = by.remove(&v.id).unwrap_or_default();
            own.sort_by_key(|r| r.tick);
            let points: Vec<(f64, f64)> =
                own.iter().map(|r| (r.kin.x, r.kin.y)).filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
            let (start, route) = if let Some(spec) = scenario.vehicle(v.id) {
                (Some((spec.start.x, spec.start.y)), spec.route.iter().map(|w| (w.x, w.y)).collect())
            } else if let Some(t) = scenario.intruders.iter().find(|t| t.id == v.id) {
                (Some((t.start.x, t.start.y)), vec![(t.goal.x, t.goal.y)])
            } else {
                (points.first().copied(), Vec::new())
            };
            Track {
                label: v.label(),
                color: v.color,
                stroke: v.stroke(),
                points,
                start,
                route,
                closest: closest_approach(&own, least.get(&v.id)),
            }
        })
        .collect();
    Trajectories {
        title: format!("{head} · trajectories"),
        tracks,
        obstacles: scenario.obstacles.iter().map(|o| ((o.center[0], o.center[1]), o.radius)).collect(),
        r_safe: scenario.params.r_safe,
    }
}

impl Trajectories {
    /// The box holding every track, marker, obstacle and `R_s` circle.
    fn extent(&self) -> ((f64, f64), (f64, f64)) {
        let (mut x, mut y) = ((f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
        let mut add = |p: (f64, f64), r: f64| {
            if p.0.is_finite() && p.1.is_finite() {
                x = (x.0.min(p.0 - r), x.1.max(p.0 + r));
                y = (y.0.min(p.1 - r), y.1.max(p.1 + r));
            }
        };
        for t in &self.tracks {
            t.points.iter().chain(&t.start).chain(&t.route).for_each(|&p| add(p, 0.0));
            if let Some((c, _)) = t.closest {
                add(c, self.r_safe);
            }
        }
        for &(c, r) in &self.obstacles {
            add(c, r.max(0.0));
        }
        (x, y)
    }
}

/// Ranges with the same metres per pixel on both axes, for a plotting area of `px` pixels.
fn equal_axes(x: (f64, f64), y: (f64, f64), px: (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (x, y) = (padded(x.0, x.1, 0.04, 1.0), padded(y.0, y.1, 0.04, 1.0));
    let (w, h) = (px.0.max(1) as f64, px.1.max(1) as f64);
    let scale = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
    let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
    ((cx - 0.5 * scale * w, cx + 0.5 * scale * w), (cy - 0.5 * scale * h, cy + 0.5 * scale * h))
}

fn circle_points(c: (f64, f64), r: f64) -> Vec<(f64, f64)> {
    (0..=96)
        .map(|k| {
            let a = k as f64 / 96.0 * std::f64::consts::TAU;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        })
        .collect()
}

impl Figure for Trajectories {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, target: Target) -> Drawn {
        let (main, strip) = layout(root, &self.title)?;
        let builder = || {
            let mut b = ChartBuilder::on(&main);
            b.margin(MARGIN).x_label_area_size(X_LABEL_AREA).y_label_area_size(Y_LABEL_AREA);
            b
        };
        // The plotting area's size does not depend on the ranges: measure it first.
        let px = builder().build_cartesian_2d(0.0..1.0, 0.0..1.0).map_err(err)?.plotting_area().dim_in_pixel();
        let (xr, yr) = self.extent();
        let (xr, yr) = equal_axes(xr, yr, px);
        let mut chart = builder().build_cartesian_2d(xr.0..xr.1, yr.0..yr.1).map_err(err)?;
        draw_mesh(&mut chart, "x [m]", "y [m]")?;
        let area = chart.plotting_area();
        let grey = RGBColor(200, 200, 200);
        for &(c, r) in &self.obstacles {
            if r > 0.0 {
                area.draw(&Polygon::new(circle_points(c, r), grey.filled())).map_err(err)?;
                draw_polyline(area, circle_points(c, r), Stroke::Solid, BLACK.stroke_width(1), target)?;
            }
        }
        let pen = Ink::for_fleet(self.tracks.len());
        let circled = |t: &&Track| t.closest.filter(|&(_, d)| pen.every_closest_approach || d < self.r_safe);
        for (t, (c, _)) in self.tracks.iter().filter_map(|t| Some((t, circled(&t)?))) {
            draw_polyline(area, circle_points(c, self.r_safe), Stroke::Dashed, t.color.stroke_width(2), target)?;
            area.draw(&Circle::new(c, 4, t.color.filled())).map_err(err)?;
        }
        for t in &self.tracks {
            draw_polyline(area, t.points.clone(), t.stroke, t.color.stroke_width(pen.track), target)?;
        }
        for t in &self.tracks {
            let marker = t.color.stroke_width(pen.marker_stroke);
            if let Some(s) = t.start {
                area.draw(&Circle::new(s, pen.start, marker)).map_err(err)?;
            }
            for (k, &w) in t.route.iter().enumerate() {
                let size = if k + 1 == t.route.len() { pen.goal } else { pen.waypoint };
                area.draw(&Cross::new(w, size, marker)).map_err(err)?;
            }
        }
        for &(c, _) in &self.obstacles {
            area.draw(&Circle::new(c, 6, BLACK.filled())).map_err(err)?;
        }
        let mut legend: Vec<LegendEntry> = self
            .tracks
            .iter()
            .map(|t| LegendEntry::new(Swatch::Line { color: t.color, stroke: t.stroke, width: 3 }, t.label.clone()))
            .collect();
        let ink = RGBColor(60, 60, 60);
        legend.push(LegendEntry::new(Swatch::HollowCircle(ink), "start"));
        legend.push(LegendEntry::new(Swatch::Cross(ink), "goal"));
        if !self.obstacles.is_empty() {
            legend.push(LegendEntry::new(Swatch::Dot(BLACK), "obstacle"));
        }
        if self.tracks.iter().any(|t| circled(&t).is_some()) {
            let at = if pen.every_closest_approach { "around\nclosest approach" } else { "where\nseparation was lost" };
            legend.push(LegendEntry::new(Swatch::DashedCircle(ink), format!("R_s = {} m {at}", self.r_safe)));
        }
        draw_legend(&strip, &legend, target)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fleet_beyond_the_threshold_is_drawn_as_its_spread_and_a_smaller_one_per_vehicle() {
        use uavca_common::model::params::Params;
        use uavca_common::model::scenario::{circle, CircleSpec};
        for (n, curves) in [(FLEET_VIEW_ABOVE as u32, FLEET_VIEW_ABOVE), (FLEET_VIEW_ABOVE as u32 + 1, 3)] {
            let spec = CircleSpec {
                n,
                radius: 30.0,
                dt: 0.01,
                duration: None,
                seed: 1,
                jitter: 0.0,
                params: Params::default(),
            };
            let scenario = circle(&spec).unwrap();
            let samples: Vec<Sample> = (0..4)
                .flat_map(|tick| {
                    (0..n).map(move |id| Sample {
                        tick,
                        t: tick as f64 * 0.01,
                        id,
                        d_tsd: 2.0 + f64::from(id),
                        eta_sf: 1.0,
                        nearest: None,
                    })
                })
                .collect();
            let vehicles = Vehicles::new(&scenario, &[], &samples);
            let d = distance("h", &scenario, &vehicles, &samples, 1);
            assert_eq!(d.curves.len(), curves, "{n} vehicles");
            let s = safety("h", &vehicles, &samples, 1);
            assert_eq!(s.curves.len(), curves, "{n} vehicles");
            if curves == 3 {
                // The axis fits what is drawn: the median (id 15 of 0..=30, d = 17), not vehicle 30's 32 m.
                assert!(d.y_range.1 < 20.0, "{:?}", d.y_range);
                assert!(d.notes[0].starts_with(&format!("{n} vehicles")), "{:?}", d.notes);
            } else {
                assert!(d.y_range.1 > 2.0 + f64::from(n - 1), "{:?}", d.y_range);
            }
        }
    }

    #[test]
    fn equal_axes_have_the_same_metres_per_pixel() {
        let (x, y) = equal_axes((0.0, 10.0), (0.0, 2.0), (800, 600));
        let (sx, sy) = ((x.1 - x.0) / 800.0, (y.1 - y.0) / 600.0);
        assert!((sx - sy).abs() < 1e-12);
        assert!(x.0 <= 0.0 && x.1 >= 10.0 && y.0 <= 0.0 && y.1 >= 2.0);
    }

    #[test]
    fn safety_cap_ignores_one_huge_value() {
        let mut v: Vec<f64> = (1..=100).map(|k| k as f64 / 100.0).collect();
        v.push(1e6);
        let cap = safety_cap(&mut v).unwrap();
        assert!((0.95..=1.5).contains(&cap), "{cap}");
        // Spikes in more than 5 % of the samples: the upper quartile bounds the axis.
        let mut v: Vec<f64> = (0..100).map(|k| if k < 10 { 100.0 + k as f64 } else { 1.0 }).collect();
        assert_eq!(safety_cap(&mut v), Some(4.0));
        // Nothing unusual: everything shows.
        let mut v: Vec<f64> = (1..=100).map(|k| k as f64).collect();
        assert_eq!(safety_cap(&mut v), Some(100.0));
        assert_eq!(safety_cap(&mut []), None);
    }

    #[test]
    fn time_segments_break_at_gaps_and_non_finite_values() {
        let s = |tick: u64, v: f64| Sample { tick, t: tick as f64, id: 0, d_tsd: v, eta_sf: v, nearest: None };
        let all = [s(0, 1.0), s(1, 2.0), s(2, f64::INFINITY), s(3, 3.0), s(4, 4.0), s(7, 5.0), s(8, 6.0)];
        let segs = time_segments(all.iter().map(|s| (s.tick, s.t, s.d_tsd)), 1);
        assert_eq!(
            segs,
            vec![vec![(0.0, 1.0), (1.0, 2.0)], vec![(3.0, 3.0), (4.0, 4.0)], vec![(7.0, 5.0), (8.0, 6.0)]]
        );
    }
}
