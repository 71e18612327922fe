//! The emulated radio link (docs/MODEL.md §7): which state reaches which vehicle, and when.
//!
//! Every draw is made per (source, destination, tick) by the counter-based
//! generator, so the fate of a message is the same whichever process asks,
//! in whatever order.

use crate::model::by_id::position_by_id;
use crate::model::geometry::Vec2;
use crate::model::rng::{draw_unit, Stream};
use crate::model::scenario::Scenario;
use crate::model::spatial::{Grid, PairSearch};
use crate::proto::to_world::StateReport;
use serde::Serialize;
use std::collections::BTreeMap;

/// The link's parameters, from `[link]`, `params.r_detect`, `sim.dt` and `sim.seed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkModel {
    pub seed: u64,
    pub delay: f64,
    pub jitter: f64,
    pub loss: f64,
    pub r_detect: f64,
    pub dt: f64,
}

/// What becomes of one state sent from `src` to `dst` at `tick`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fate {
    /// The receiver was beyond `R_d` at the send tick: never delivered (3).
    OutOfRange,
    /// Dropped with the loss probability.
    Lost,
    /// Delivered after `delay` seconds; in lockstep after `ticks` whole ticks.
    Delivered { delay: f64, ticks: u64 },
}

impl LinkModel {
    pub fn from_scenario(s: &Scenario) -> Self {
        LinkModel {
            seed: s.sim.seed,
            delay: s.link.delay,
            jitter: s.link.jitter,
            loss: s.link.loss,
            r_detect: s.params.r_detect,
            dt: s.sim.dt,
        }
    }

    /// Delay in whole ticks for a delay in seconds (lockstep rounds to the nearest tick).
    pub fn ticks_for(&self, delay: f64) -> u64 {
        (delay / self.dt).round().max(0.0) as u64
    }

    /// The smallest delay any message can have, in ticks. At 1 or more,
    /// picture(k) holds only states of earlier ticks; at 0 it holds states
    /// of tick k, which a lockstep tick relays before it asks (docs/MODEL.md §7).
    pub fn min_delay_ticks(&self) -> u64 {
        self.ticks_for(self.delay)
    }

    /// The fate of the state `src` sends `dst` at `tick`, at distance `distance`.
    pub fn fate(&self, src: u32, dst: u32, tick: u64, distance: f64) -> Fate {
        if distance >= self.r_detect {
            return Fate::OutOfRange;
        }
        if self.loss > 0.0 && draw_unit(self.seed, Stream::LinkLoss, src as u64, dst as u64, tick) < self.loss {
            return Fate::Lost;
        }
        let delay = if self.jitter > 0.0 {
            self.delay + self.jitter * draw_unit(self.seed, Stream::LinkJitter, src as u64, dst as u64, tick)
        } else {
            self.delay
        };
        Fate::Delivered { delay, ticks: self.ticks_for(delay) }
    }
}

/// Link counters for `summary.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct LinkStats {
    /// (source, destination) sends attempted.
    pub sent: u64,
    pub delivered: u64,
    /// Dropped by the loss draw.
    pub dropped: u64,
    /// Not sent: the receiver was beyond `R_d`.
    pub out_of_range: u64,
    /// Ages of delivered states at delivery, for the percentiles.
    #[serde(skip)]
    pub ages: AgeHistogram,
}

/// Distinct ages an [`AgeHistogram`] keeps before it coarsens its bins.
const MAX_AGE_BINS: usize = 1 << 16;

/// Delivered ages in nanoseconds, counted per value: exact while there are at
/// most [`MAX_AGE_BINS`] distinct ages (every virtual-clock run), then binned
/// by powers of two nanoseconds, so its memory never grows with the run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AgeHistogram {
    /// Bins are `1 << shift` ns wide.
    shift: u32,
    counts: BTreeMap<u64, u64>,
    total: u64,
    max: u64,
}

impl AgeHistogram {
    pub fn add(&mut self, age_ns: u64) {
        *self.counts.entry(age_ns >> self.shift << self.shift).or_default() += 1;
        self.total += 1;
        self.max = self.max.max(age_ns);
        while self.counts.len() > MAX_AGE_BINS {
            self.shift += 1;
            let shift = self.shift;
            let mut coarser = BTreeMap::new();
            for (age, n) in std::mem::take(&mut self.counts) {
                *coarser.entry(age >> shift << shift).or_default() += n;
            }
            self.counts = coarser;
        }
    }

    /// Ages counted.
    pub fn len(&self) -> u64 {
        self.total
    }

    pub fn is_empty(&self) -> bool {
        self.total == 0
    }

    /// `(age [s], count)` per bin, youngest first.
    pub fn bins(&self) -> impl Iterator<Item = (f64, u64)> + '_ {
        self.counts.iter().map(|(&age, &n)| (age as f64 / 1e9, n))
    }

    /// The age at rank `round((len - 1) q)` in sorted order [s].
    fn quantile(&self, q: f64) -> Option<f64> {
        let rank = ((self.total.checked_sub(1)?) as f64 * q).round() as u64;
        let mut seen = 0;
        for (&age, &n) in &self.counts {
            seen += n;
            if seen > rank {
                return Some(age as f64 / 1e9);
            }
        }
        None
    }
}

/// Percentiles of delivered age [s].
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct AgePercentiles {
    pub p50: Option<f64>,
    pub p90: Option<f64>,
    pub p99: Option<f64>,
    pub max: Option<f64>,
}

/// The vehicles the link delivers to this tick, `(id, x, y)` by id, and how
/// to find those near a sender.
#[derive(Debug, Clone)]
pub struct Receivers {
    list: Vec<(u32, f64, f64)>,
    /// `None`: every receiver is a candidate (the all-pairs oracle).
    grid: Option<Grid>,
}

impl Receivers {
    /// `list` sorted by id; the grid's cells are `r_detect` wide.
    pub fn new(list: Vec<(u32, f64, f64)>, r_detect: f64, search: PairSearch) -> Self {
        debug_assert!(list.windows(2).all(|w| w[0].0 < w[1].0), "receivers by id");
        let grid = match search {
            PairSearch::Grid => Some(Grid::new(list.iter().map(|&(_, x, y)| Vec2::new(x, y)).collect(), r_detect)),
            PairSearch::AllPairs => None,
        };
        Receivers { list, grid }
    }

    /// Every receiver, each a candidate (the all-pairs oracle).
    pub fn all(list: Vec<(u32, f64, f64)>) -> Self {
        Receivers::new(list, 0.0, PairSearch::AllPairs)
    }
}

impl LinkModel {
    /// Sends `s` (stamped `tick`) to each receiver other than its source:
    /// counts every send and puts the deliveries in `out` (cleared) as `(receiver, delay [s],
    /// delay [ticks])`, by receiver id. The one place a send is decided, for
    /// the lockstep buffer and the realtime relay alike. Only receivers the
    /// grid puts near the sender are looked at; the others are beyond `R_d`
    /// (3) and counted out of range without a draw, as [`LinkModel::fate`] would.
    pub fn route(
        &self,
        stats: &mut LinkStats,
        s: &StateReport,
        receivers: &Receivers,
        near: &mut Vec<u32>,
        out: &mut Vec<(u32, f64, u64)>,
    ) {
        let list = &receivers.list;
        match &receivers.grid {
            Some(g) => g.near(Vec2::new(s.kin.x, s.kin.y), self.r_detect, near),
            None => {
                near.clear();
                near.extend(0..list.len() as u32);
            }
        }
        let others = list.len() as u64 - position_by_id(list, s.id, |r| r.0).is_some() as u64;
        stats.sent += others;
        stats.out_of_range += others;
        out.clear();
        for &k in near.iter() {
            let (dst, x, y) = list[k as usize];
            if dst == s.id {
                continue;
            }
            let distance = ((s.kin.x - x).powi(2) + (s.kin.y - y).powi(2)).sqrt();
            match self.fate(s.id, dst, s.tick, distance) {
                Fate::OutOfRange => continue,
                Fate::Lost => stats.dropped += 1,
                Fate::Delivered { delay, ticks } => out.push((dst, delay, ticks)),
            }
            stats.out_of_range -= 1;
        }
    }
}

impl LinkStats {
    /// Counts a delivery `age_ns` after the tick its state was stamped with.
    pub fn delivered(&mut self, age_ns: u64) {
        self.delivered += 1;
        self.ages.add(age_ns);
    }

    pub fn age_percentiles(&self) -> AgePercentiles {
        let a = &self.ages;
        let max = (!a.is_empty()).then(|| a.max as f64 / 1e9);
        AgePercentiles { p50: a.quantile(0.5), p90: a.quantile(0.9), p99: a.quantile(0.99), max }
    }
}

/// How the link keys the states in flight: the one thing the two clocks do differently.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkClock {
    /// Lockstep: a delay is a whole number of ticks; keys are ticks.
    Ticks,
    /// Realtime (wall or virtual): a delay is continuous; keys are nanoseconds since the start.
    Nanos,
}

/// The relay: states in flight to their receivers, keyed by when they are due.
#[derive(Debug, Clone)]
pub struct RelayBuffer {
    pub model: LinkModel,
    clock: LinkClock,
    /// `due -> (receiver, state)` in send order: one push per delivery, and
    /// the order of `(due, send order)` without a tree node per state.
    in_flight: BTreeMap<u64, Vec<(u32, StateReport)>>,
    pub stats: LinkStats,
}

impl RelayBuffer {
    pub fn new(model: LinkModel, clock: LinkClock) -> Self {
        RelayBuffer { model, clock, in_flight: BTreeMap::new(), stats: LinkStats::default() }
    }

    pub fn clock(&self) -> LinkClock {
        self.clock
    }

    /// Sends each state to each receiver in `receivers` (the vehicles that
    /// fly an agent), applying the link model. `at` is the send
    /// time in this buffer's keys: the tick (lockstep) or nanoseconds (realtime).
    pub fn send(&mut self, states: &[StateReport], receivers: &Receivers, at: u64) {
        let (mut near, mut routes) = (Vec::new(), Vec::new());
        for s in states {
            self.model.route(&mut self.stats, s, receivers, &mut near, &mut routes);
            for &(dst, delay, ticks) in &routes {
                let after = match self.clock {
                    LinkClock::Ticks => ticks,
                    LinkClock::Nanos => nanos(delay),
                };
                self.in_flight.entry(at.saturating_add(after)).or_default().push((dst, *s));
            }
        }
    }

    /// When the next state in flight is due, in this buffer's keys.
    pub fn next_due(&self) -> Option<u64> {
        self.in_flight.keys().next().copied()
    }

    /// The states due at or before `now` (in this buffer's keys), per
    /// receiver, sorted by (source, tick). Every one is counted delivered,
    /// with its age measured from the tick it was stamped with.
    pub fn deliver(&mut self, now: u64) -> Pictures {
        let dt = nanos(self.model.dt);
        let now_ns = match self.clock {
            LinkClock::Ticks => now.saturating_mul(dt),
            LinkClock::Nanos => now,
        };
        let later = self.in_flight.split_off(&now.saturating_add(1));
        let mut due: Vec<(u32, StateReport)> = Vec::new();
        for (_, bucket) in std::mem::replace(&mut self.in_flight, later) {
            for &(_, s) in &bucket {
                self.stats.delivered(now_ns.saturating_sub(s.tick.saturating_mul(dt)));
            }
            due.extend(bucket);
        }
        // Stable: equal keys keep their order of (due, send order).
        due.sort_by_key(|(dst, s)| (*dst, s.id, s.tick));
        Pictures(due)
    }
}

/// What the relay hands out at once: per receiver, its states sorted by
/// (source, tick); `(receiver, state)` sorted by receiver.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pictures(Vec<(u32, StateReport)>);

impl Pictures {
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The states for receiver `dst` (empty when none).
    pub fn get(&self, dst: u32) -> impl Iterator<Item = &StateReport> {
        let from = self.0.partition_point(|(d, _)| *d < dst);
        self.0[from..].iter().take_while(move |(d, _)| *d == dst).map(|(_, s)| s)
    }

    /// The states for receiver `dst`, as its picture.
    pub fn picture_of(&self, dst: u32) -> Vec<StateReport> {
        self.get(dst).copied().collect()
    }
}

/// Seconds as whole nanoseconds, the unit of every realtime clock here
/// (integers, so a sum of delays and ticks is exact and portable).
pub fn nanos(seconds: f64) -> u64 {
    // `as` saturates: negative and NaN give 0, huge values u64::MAX.
    (seconds * 1e9).round() as u64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::modes::Mode;

    fn report(id: u32, tick: u64, x: f64) -> StateReport {
        StateReport::on_x_axis(id, tick, x, Mode::Safe)
    }

    fn model(delay: f64, jitter: f64, loss: f64) -> LinkModel {
        LinkModel { seed: 9, delay, jitter, loss, r_detect: 3.0, dt: 0.01 }
    }

    #[test]
    fn delay_in_whole_ticks_and_range_cut() {
        let mut r = RelayBuffer::new(model(0.03, 0.0, 0.0), LinkClock::Ticks);
        r.send(
            &[report(1, 5, 0.0), report(2, 5, 2.0), report(3, 5, 10.0)],
            &Receivers::new(vec![(1, 0.0, 0.0), (2, 2.0, 0.0), (3, 10.0, 0.0)], 3.0, PairSearch::Grid),
            5,
        );
        assert!(r.deliver(7).is_empty());
        assert_eq!(r.next_due(), Some(8));
        let got = r.deliver(8);
        assert_eq!(got.get(1).map(|s| s.id).collect::<Vec<_>>(), vec![2]);
        assert_eq!(got.get(2).map(|s| s.id).collect::<Vec<_>>(), vec![1]);
        assert_eq!(got.get(3).count(), 0);
        assert_eq!(r.stats.out_of_range, 4);
        assert_eq!(r.stats.delivered, 2);
        assert_eq!(r.stats.age_percentiles().p50, Some(0.03));
    }

    #[test]
    fn continuous_delays_are_exact_in_nanoseconds() {
        let mut r = RelayBuffer::new(model(0.0237, 0.0, 0.0), LinkClock::Nanos);
        // Stamped at tick 5 (50 ms), received by the world 1 ms later.
        let at = nanos(0.051);
        r.send(&[report(1, 5, 0.0)], &Receivers::all(vec![(2, 1.0, 0.0)]), at);
        assert_eq!(r.next_due(), Some(at + nanos(0.0237)));
        assert!(r.deliver(at + nanos(0.0237) - 1).is_empty());
        let got = r.deliver(at + nanos(0.0237));
        assert_eq!(got.get(2).count(), 1);
        // Age from the stamp: 1 ms of turnaround plus the injected delay, exactly.
        assert_eq!(r.stats.ages.bins().collect::<Vec<_>>(), vec![(0.0247, 1)]);
    }

    #[test]
    fn fates_are_order_independent_and_loss_matches_probability() {
        let m = model(0.0, 0.05, 0.2);
        let a: Vec<Fate> = (0..1000).map(|k| m.fate(1, 2, k, 1.0)).collect();
        let b: Vec<Fate> =
            (0..1000).rev().map(|k| m.fate(1, 2, k, 1.0)).collect::<Vec<_>>().into_iter().rev().collect();
        assert_eq!(a, b);
        let lost = a.iter().filter(|f| matches!(f, Fate::Lost)).count();
        assert!((150..250).contains(&lost), "lost {lost}");
        for f in &a {
            if let Fate::Delivered { delay, ticks } = f {
                assert!((0.0..=0.05).contains(delay));
                assert!(*ticks <= 5);
            }
        }
        assert_ne!(m.fate(1, 2, 3, 1.0), Fate::OutOfRange);
        assert_eq!(m.fate(1, 2, 3, 3.0), Fate::OutOfRange);
    }

    #[test]
    fn age_percentiles_are_exact_while_few_and_bounded_when_many() {
        let mut few = LinkStats::default();
        for age in [30, 10, 20, 40, 50] {
            few.delivered(age * 1_000_000);
        }
        let p = few.age_percentiles();
        assert_eq!((p.p50, p.p90, p.max), (Some(0.03), Some(0.05), Some(0.05)));
        let mut many = AgeHistogram::default();
        for k in 0..(4 * MAX_AGE_BINS as u64) {
            many.add(1_000_000 + k * 7);
        }
        assert!(many.counts.len() <= MAX_AGE_BINS && many.len() == 4 * MAX_AGE_BINS as u64);
        let median = many.quantile(0.5).unwrap();
        let exact = (1_000_000 + 2 * MAX_AGE_BINS as u64 * 7) as f64 / 1e9;
        assert!((median - exact).abs() < 1e-6, "{median} vs {exact}");
    }
}
