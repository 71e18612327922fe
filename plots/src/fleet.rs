//! How a large fleet is drawn: the time plots show the fleet's spread per tick
//! instead of a line per vehicle, and the track plot thins its ink.

use crate::figure::{color, Curve, Stroke};
use uavca_common::record::metrics::Sample;

/// More vehicles than this and the plots draw the fleet, not each vehicle: a
/// hundred overlapping lines show their colours and nothing else.
pub(crate) const FLEET_VIEW_ABOVE: usize = 30;

/// The value at rank `ceil(p n)` of `sorted` (nearest rank; `p` in [0, 1],
/// 0 the minimum). `sorted` must not be empty.
pub(crate) fn nearest_rank(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() as f64 * p).ceil() as usize).clamp(1, sorted.len()) - 1]
}

/// The statistics of the fleet view, with their legend labels and colours.
const STATISTICS: [(&str, f64, usize); 3] =
    [("fleet minimum", 0.0, 3), ("10th percentile", 0.1, 1), ("median", 0.5, 0)];

/// `(tick, t, [minimum, 10th percentile, median])` of `value` over the
/// vehicles sampled at each kept tick (a multiple of `stride`), for ticks
/// with a finite value; `samples` in tick order, as the run records them. A
/// thinned trace also holds each vehicle's closest approach at its own tick:
/// one vehicle there, not the fleet, so such ticks are left out.
pub(crate) fn spread(samples: &[Sample], stride: u64, value: impl Fn(&Sample) -> f64) -> Vec<(u64, f64, [f64; 3])> {
    let mut out = Vec::new();
    let whole = samples.chunk_by(|a, b| a.tick == b.tick).filter(|tick| tick[0].tick.is_multiple_of(stride.max(1)));
    for tick in whole {
        let mut values: Vec<f64> = tick.iter().map(&value).filter(|v| v.is_finite()).collect();
        if values.is_empty() {
            continue;
        }
        values.sort_by(f64::total_cmp);
        let stat = STATISTICS.map(|(_, p, _)| nearest_rank(&values, p));
        out.push((tick[0].tick, tick[0].t, stat));
    }
    out
}

/// The fleet view's curves of `value`, broken where ticks were thinned beyond `stride`.
pub(crate) fn fleet_curves(samples: &[Sample], stride: u64, value: impl Fn(&Sample) -> f64) -> Vec<Curve> {
    let spread = spread(samples, stride, value);
    STATISTICS
        .iter()
        .enumerate()
        .map(|(k, &(label, _, palette))| Curve {
            label: label.into(),
            color: color(palette),
            stroke: Stroke::Solid,
            width: 2,
            segments: crate::segments::time_segments(spread.iter().map(|&(tick, t, s)| (tick, t, s[k])), stride),
            markers: false,
            errors: Vec::new(),
        })
        .collect()
}

/// Line widths and marker sizes of the track plot [px].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ink {
    pub track: u32,
    pub marker_stroke: u32,
    pub start: i32,
    pub goal: i32,
    pub waypoint: i32,
    /// Draw the `R_s` circle at every vehicle's closest approach, or only
    /// where separation was lost (a thousand circles hide the tracks).
    pub every_closest_approach: bool,
}

impl Ink {
    pub(crate) fn for_fleet(vehicles: usize) -> Ink {
        if vehicles > FLEET_VIEW_ABOVE {
            Ink { track: 1, marker_stroke: 1, start: 3, goal: 4, waypoint: 2, every_closest_approach: false }
        } else {
            Ink { track: 3, marker_stroke: 3, start: 8, goal: 9, waypoint: 6, every_closest_approach: true }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(tick: u64, id: u32, d: f64) -> Sample {
        Sample { tick, t: tick as f64 * 0.1, id, d_tsd: d, eta_sf: d, nearest: None }
    }

    #[test]
    fn the_spread_is_the_minimum_10th_percentile_and_median_of_each_tick() {
        // Tick 0: 1..=20 (min 1, p10 = rank 2 = 2, median = rank 10 = 10); tick 1: one
        // finite value; tick 2: none finite, so no point.
        let mut samples: Vec<Sample> = (1..=20).map(|k| sample(0, k, k as f64)).collect();
        samples.push(sample(1, 0, f64::INFINITY));
        samples.push(sample(1, 1, 7.0));
        samples.push(sample(2, 0, f64::NAN));
        let s = spread(&samples, 1, |s| s.d_tsd);
        assert_eq!(s, vec![(0, 0.0, [1.0, 2.0, 10.0]), (1, 0.1, [7.0, 7.0, 7.0])]);
        // Thinned to every second tick: tick 1 (a closest approach of a thinned
        // trace, say) is not the fleet's.
        assert_eq!(spread(&samples, 2, |s| s.d_tsd), vec![(0, 0.0, [1.0, 2.0, 10.0])]);
    }

    #[test]
    fn the_fleet_curves_break_where_ticks_are_missing() {
        let samples: Vec<Sample> =
            [0, 1, 2, 5, 6].iter().flat_map(|&t| (0..3).map(move |id| sample(t, id, 1.0))).collect();
        let curves = fleet_curves(&samples, 1, |s| s.d_tsd);
        assert_eq!(curves.len(), 3);
        assert_eq!(curves[0].label, "fleet minimum");
        assert!(curves.iter().all(|c| c.segments.len() == 2), "a gap of three ticks breaks each curve");
        // Every second tick kept: 0, 2 and 6 are whole (1 and 5 are not kept); 2 to 6 is a gap.
        let ticks = |c: &Curve| c.segments.iter().map(|seg| seg.len()).collect::<Vec<_>>();
        let curves = fleet_curves(&samples, 2, |s| s.d_tsd);
        assert_eq!(ticks(&curves[2]), vec![2, 2], "ticks 0-2, then tick 6 alone (drawn as a point)");
    }

    #[test]
    fn a_large_fleet_is_drawn_thinner() {
        let (small, large) = (Ink::for_fleet(FLEET_VIEW_ABOVE), Ink::for_fleet(FLEET_VIEW_ABOVE + 1));
        assert!(small.every_closest_approach && !large.every_closest_approach);
        assert!(large.track < small.track && large.start < small.start && large.goal < small.goal);
    }

    #[test]
    fn nearest_rank_takes_the_ceiling_rank() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!((nearest_rank(&v, 0.1), nearest_rank(&v, 0.5), nearest_rank(&v, 1.0)), (1.0, 2.0, 4.0));
        assert_eq!(nearest_rank(&v, 0.0), 1.0, "rank 0 is the minimum");
    }
}
