//! The rescue's search of the fan as flown: each heading flown out at most
//! once for both of the rescue's passes, and a heading that cannot matter
//! given up part way. The law's hot spot (301 headings of 30 steps each at
//! the defaults); the result is [`best_as_flown`]'s on the whole margins, bit
//! for bit (tested).

use crate::model::dynamics::Kinematics;
use crate::model::params::Params;
use crate::model::policy::cone::flown::{best_as_flown, flown_margin_below, RESCUE_MARGIN};
use crate::model::policy::situation::Contact;

/// The fan `cands` with the flown margins found so far.
pub(super) struct FlownFan<'a> {
    cands: &'a [f64],
    contacts: &'a [Contact],
    own: &'a Kinematics,
    p: &'a Params,
    /// Per candidate: its whole margin, or a margin so far below any floor
    /// [`best_as_flown`] could use in a pass of this rescue.
    margins: Vec<Option<f64>>,
}

impl<'a> FlownFan<'a> {
    pub(super) fn new(cands: &'a [f64], contacts: &'a [Contact], own: &'a Kinematics, p: &'a Params) -> Self {
        FlownFan { cands, contacts, own, p, margins: vec![None; cands.len()] }
    }

    /// [`best_as_flown`] of `start` over the candidates `keep` admits.
    ///
    /// Why giving up is exact: [`best_as_flown`] uses a margin only as the
    /// top (to beat `start` by [`RESCUE_MARGIN`]) or against the floor
    /// `min(top - RESCUE_MARGIN, 0)`. With `known` the largest of `start`'s
    /// margin and the whole margins found, a heading whose margin so far is
    /// below `min(known - RESCUE_MARGIN, 0)` is below that floor whenever the
    /// top beats `start`, and below the top: it can be neither. A later pass
    /// over more headings starts from this pass's result, whose floor is no
    /// lower, so what was given up stays irrelevant there too.
    pub(super) fn best(&mut self, start: (f64, f64), keep: &dyn Fn(f64) -> bool) -> (f64, f64) {
        let mut known = start.1;
        let mut scored = Vec::with_capacity(self.cands.len());
        for (&h, m) in self.cands.iter().zip(self.margins.iter_mut()) {
            if !keep(h) {
                continue;
            }
            let give_up = (known - RESCUE_MARGIN).min(0.0);
            let margin = *m.get_or_insert_with(|| flown_margin_below(h, self.contacts, self.own, self.p, give_up));
            known = known.max(margin);
            scored.push((h, margin));
        }
        best_as_flown(start, &scored)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::Vec2;
    use crate::model::modes::Other;
    use crate::model::policy::cone::flown::scored;
    use crate::model::policy::cone::headings::candidates;
    use proptest::prelude::*;

    fn contact(id: u32, (px, py): (f64, f64), (vx, vy): (f64, f64)) -> Contact {
        let p = Vec2::new(px, py);
        Contact {
            other: Other::Vehicle(id),
            p,
            v: Vec2::new(vx, vy),
            d: p.norm(),
            radius: 0.0,
            cooperative: true,
            uncertainty: 0.0,
            age: 0.0,
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// The pruned search returns what the whole search does, bit for bit,
        /// in both passes of a rescue (kept headings, then the whole fan).
        #[test]
        fn giving_up_changes_no_choice(
            psi in -3.1..3.1f64,
            others in proptest::collection::vec(((-3.0..3.0f64, -3.0..3.0f64), (-5.0..5.0f64, -5.0..5.0f64)), 1..5),
            start_margin in -1.5..0.0f64,
            cut in -1.6..1.6f64,
        ) {
            let p = Params::default();
            let own = Kinematics { x: 0.0, y: 0.0, psi, v: p.speed };
            let contacts: Vec<Contact> = others.iter().enumerate().map(|(i, &(q, v))| contact(i as u32, q, v)).collect();
            let cands = candidates(psi, psi + cut, &p);
            let all = scored(&cands, &contacts, &own, &p);
            let keep = |h: f64| crate::model::geometry::wrap_angle(h - psi) < cut;
            let kept: Vec<(f64, f64)> = all.iter().copied().filter(|&(h, _)| keep(h)).collect();
            let mut fan = FlownFan::new(&cands, &contacts, &own, &p);
            let start = (psi, start_margin);
            let first = fan.best(start, &keep);
            prop_assert_eq!(first, best_as_flown(start, &kept));
            prop_assert_eq!(fan.best(first, &|_| true), best_as_flown(first, &all));
        }
    }
}
