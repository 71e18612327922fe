//! The fan's indices in order of a cost (nearest the bearing, or the chosen
//! heading, first), produced as they are read: the merge of the costs'
//! monotone runs, so a search that stops early orders only what it read.
//!
//! Exact: the order is by `(cost, index)` (the cost by `total_cmp`), a total
//! order on distinct pairs, so it is unique; each run is already in it
//! (a non-decreasing run forward, a strictly decreasing one backward), and
//! merging them by it gives what sorting all gives, bit for bit (tested).

use std::cmp::Ordering;

/// Runs merged by scanning their heads; with more, the indices are sorted at
/// once. The fan's costs rise away from one heading: two or three runs (more
/// only where rounding in the last bits breaks a run).
const MAX_RUNS: usize = 8;

/// One monotone run of indices `lo..hi`, read forward (non-decreasing costs) or backward (strictly decreasing).
#[derive(Debug, Clone, Copy)]
struct Run {
    lo: usize,
    hi: usize,
    forward: bool,
}

impl Run {
    fn head(&self) -> Option<usize> {
        (self.lo < self.hi).then(|| if self.forward { self.lo } else { self.hi - 1 })
    }

    fn advance(&mut self) {
        if self.forward {
            self.lo += 1;
        } else {
            self.hi -= 1;
        }
    }
}

/// Indices by their costs, nearest first, ties in index order.
pub(super) struct NearestFirst {
    costs: Vec<f64>,
    runs: Vec<Run>,
    /// When the costs have more than [`MAX_RUNS`] runs: all indices, sorted.
    sorted: Option<std::vec::IntoIter<usize>>,
}

/// `a` before `b` in the order: by cost, then index.
fn before(costs: &[f64], a: usize, b: usize) -> bool {
    costs[a].total_cmp(&costs[b]).then(a.cmp(&b)) == Ordering::Less
}

impl NearestFirst {
    pub(super) fn new(costs: impl Iterator<Item = f64>) -> NearestFirst {
        let costs: Vec<f64> = costs.collect();
        let runs = runs_of(&costs);
        if runs.len() <= MAX_RUNS {
            return NearestFirst { costs, runs, sorted: None };
        }
        let mut all: Vec<usize> = (0..costs.len()).collect();
        all.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)));
        NearestFirst { costs, runs: Vec::new(), sorted: Some(all.into_iter()) }
    }
}

/// The maximal runs of `costs`: strictly decreasing, or non-decreasing.
fn runs_of(costs: &[f64]) -> Vec<Run> {
    let mut runs = Vec::new();
    let mut lo = 0;
    while lo < costs.len() {
        let falls = |j: usize| costs[j].total_cmp(&costs[j - 1]) == Ordering::Less;
        let forward = !(lo + 1 < costs.len() && falls(lo + 1));
        let mut hi = lo + 1;
        while hi < costs.len() && falls(hi) != forward {
            hi += 1;
        }
        runs.push(Run { lo, hi, forward });
        lo = hi;
    }
    runs
}

impl Iterator for NearestFirst {
    type Item = usize;

    fn next(&mut self) -> Option<usize> {
        if let Some(sorted) = &mut self.sorted {
            return sorted.next();
        }
        let mut best: Option<(usize, usize)> = None;
        for (r, run) in self.runs.iter().enumerate() {
            if let Some(i) = run.head() {
                if best.is_none_or(|(_, b)| before(&self.costs, i, b)) {
                    best = Some((r, i));
                }
            }
        }
        let (r, i) = best?;
        self.runs[r].advance();
        Some(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// What the law did before: every index sorted by `(cost, index)`.
    fn sorted(costs: &[f64]) -> Vec<usize> {
        let mut keyed: Vec<(f64, usize)> = costs.iter().copied().enumerate().map(|(i, k)| (k, i)).collect();
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        keyed.into_iter().map(|(_, i)| i).collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        /// Any costs: few values (ties), runs of every shape, and more runs than are merged.
        #[test]
        fn the_merge_is_the_sort(costs in proptest::collection::vec(prop_oneof![0.0..3.0f64, (0..4u8).prop_map(f64::from)], 0..60)) {
            prop_assert_eq!(NearestFirst::new(costs.iter().copied()).collect::<Vec<_>>(), sorted(&costs));
        }

        /// A fan's costs about a bearing, the bearing appended: its usual two or three runs.
        #[test]
        fn a_fans_order_is_the_sort(psi in -4.0..4.0f64, off in -4.0..4.0f64) {
            let p = crate::model::params::Params::default();
            let bearing = crate::model::geometry::wrap_angle(psi + off);
            let fan = crate::model::policy::cone::headings::candidates(psi, bearing, &p);
            let costs: Vec<f64> = fan.iter().map(|&h| crate::model::policy::cone::headings::cost(h, bearing)).collect();
            prop_assert!(runs_of(&costs).len() <= MAX_RUNS);
            prop_assert_eq!(NearestFirst::new(costs.iter().copied()).collect::<Vec<_>>(), sorted(&costs));
        }
    }
}
