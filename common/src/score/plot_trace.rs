//! What a run's plots draw, kept bounded while the run streams its records to
//! disk: every `stride`-th tick (all of them for runs of up to
//! [`MAX_PLOT_POINTS`] rows), plus each vehicle's closest approach, so the
//! R_s circles sit exactly where (32) was smallest.

use crate::engine::world_core::Records;
use crate::model::scenario::Scenario;
use crate::record::metrics::Sample;
use crate::record::rows::TrajectoryRow;
use std::collections::BTreeMap;

/// Rows kept for plotting at most (about as many samples again).
pub const MAX_PLOT_POINTS: u64 = 200_000;

/// The thinned rows and samples of a run.
#[derive(Debug, Clone)]
pub struct PlotTrace {
    stride: u64,
    rows: Vec<TrajectoryRow>,
    samples: Vec<Sample>,
    /// Per vehicle: its smallest finite `d_tsd` (the first tick of it) and its row there.
    closest: BTreeMap<u32, (Sample, TrajectoryRow)>,
}

impl PlotTrace {
    /// A trace whose stride keeps at most [`MAX_PLOT_POINTS`] rows of `scenario`.
    pub fn for_scenario(scenario: &Scenario) -> Self {
        let bodies = (scenario.vehicles.len() + scenario.intruders.len()) as u64;
        let stride = (scenario.ticks().saturating_mul(bodies)).div_ceil(MAX_PLOT_POINTS).max(1);
        PlotTrace { stride, rows: Vec::new(), samples: Vec::new(), closest: BTreeMap::new() }
    }

    /// Ticks between kept rows; the plots join points this far apart.
    pub fn stride(&self) -> u64 {
        self.stride
    }

    /// Keeps what the plots need of one batch of records (whole ticks).
    pub fn keep(&mut self, records: &Records) {
        let kept = |tick: u64| tick.is_multiple_of(self.stride);
        self.rows.extend(records.rows.iter().filter(|r| kept(r.tick)));
        self.samples.extend(records.samples.iter().filter(|s| kept(s.tick)));
        for s in records.samples.iter().filter(|s| s.d_tsd.is_finite()) {
            if self.closest.get(&s.id).is_some_and(|(best, _)| best.d_tsd <= s.d_tsd) {
                continue;
            }
            // Rows come by tick, then id (the world's body order): a binary search, not a scan per sample.
            if let Ok(k) = records.rows.binary_search_by_key(&(s.tick, s.id), |r| (r.tick, r.id)) {
                self.closest.insert(s.id, (*s, records.rows[k]));
            }
        }
    }

    /// The kept rows and samples in tick order, closest approaches included.
    pub fn finish(mut self) -> (Vec<TrajectoryRow>, Vec<Sample>) {
        for (sample, row) in std::mem::take(&mut self.closest).into_values() {
            if !sample.tick.is_multiple_of(self.stride) {
                self.rows.push(row);
                self.samples.push(sample);
            }
        }
        self.rows.sort_by_key(|r| (r.tick, r.id));
        self.samples.sort_by_key(|s| (s.tick, s.id));
        (self.rows, self.samples)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::flight::Flight;

    fn paper_5_2() -> Scenario {
        let path = format!("{}/../scenarios/paper-5.2.toml", env!("CARGO_MANIFEST_DIR"));
        Scenario::load(&std::fs::read_to_string(path).unwrap(), &[]).unwrap().scenario
    }

    #[test]
    fn a_small_run_is_kept_whole() {
        let s = paper_5_2();
        let mut core = Flight::new(&s).in_process().unwrap();
        let mut trace = PlotTrace::for_scenario(&s);
        assert_eq!(trace.stride(), 1);
        let all = core.take_records();
        trace.keep(&all);
        assert_eq!(trace.finish(), (all.rows, all.samples));
    }

    #[test]
    fn a_long_run_is_thinned_but_keeps_every_closest_approach() {
        let mut s = paper_5_2();
        s.sim.duration = 1e5;
        let mut trace = PlotTrace::for_scenario(&s);
        assert!(trace.stride() > 1);
        s.sim.duration = paper_5_2().sim.duration;
        let mut core = Flight::new(&s).in_process().unwrap();
        let all = core.take_records();
        // Fed tick by tick, as the run folder does.
        for tick in all.rows.chunk_by(|a, b| a.tick == b.tick) {
            let t = tick[0].tick;
            let samples = all.samples.iter().filter(|x| x.tick == t).copied().collect();
            trace.keep(&Records { rows: tick.to_vec(), samples, events: Vec::new() });
        }
        let stride = trace.stride();
        let (rows, samples) = trace.finish();
        assert!(rows.len() < all.rows.len() / 2);
        for id in s.vehicle_ids() {
            let best = |v: &[Sample]| {
                v.iter().filter(|x| x.id == id && x.d_tsd.is_finite()).map(|x| x.d_tsd).fold(f64::INFINITY, f64::min)
            };
            assert_eq!(best(&samples), best(&all.samples), "vehicle {id}");
        }
        assert!(rows.iter().all(|r| r.tick.is_multiple_of(stride) || samples.iter().any(|x| x.tick == r.tick)));
    }
}
