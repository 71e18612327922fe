//! The rescue (step 6) and its search of the fan as flown: each heading
//! flown out at most once for both of the rescue's passes, and a heading that
//! cannot matter given up part way. The law's hot spot (301 headings of 30
//! steps each at the defaults); the result is [`best_as_flown`]'s on the
//! whole margins, bit for bit (tested).

use crate::model::dynamics::Kinematics;
use crate::model::modes::Other;
use crate::model::params::Params;
use crate::model::policy::cone::flown::{best_as_flown, flown_margin, flown_margin_below, RESCUE_MARGIN};
use crate::model::policy::cone::memory::{Conflict, Pass};
use crate::model::policy::cone::passing::passes_as;
use crate::model::policy::situation::Contact;
use std::collections::BTreeMap;

/// Step 7, the rescue: the chosen heading `chosen` is admissible by Theorem
/// 1's test but short as flown ([`flown_margin`] < 0), e.g. boxed in by a
/// third vehicle, where the straight-line test judges each pair alone. Fly
/// instead the heading of the fan that is better as flown ([`best_as_flown`]),
/// first among those that keep the pass side of every cooperative partner
/// ([`keeps_partner_sides`]): breaking a side alone while the partner keeps it
/// turns both the same way into parallel flight. Only when those are all short
/// too, and more than a lone cooperative partner is in view (a lone partner does
/// its half of the pass, which the flown margin, holding its velocity, does not
/// count), the whole fan.
pub(super) fn rescue(
    chosen: f64,
    cands: &[f64],
    contacts: &[Contact],
    conflicts: &BTreeMap<Other, Conflict>,
    own: &Kinematics,
    p: &Params,
) -> f64 {
    let margin = flown_margin(chosen, contacts, own, p);
    if margin >= 0.0 {
        return chosen;
    }
    let mut fan = FlownFan::new(cands, contacts, own, p);
    let best = fan.best((chosen, margin), &|h| keeps_partner_sides(h, contacts, conflicts, own, p));
    if best.1 >= 0.0 || lone_partner(contacts, conflicts) {
        return best.0;
    }
    fan.best(best, &|_| true).0
}

/// Each heading of `pool` with its [`flown_margin`].
#[cfg(test)]
pub(super) fn scored(pool: &[f64], contacts: &[Contact], own: &Kinematics, p: &Params) -> Vec<(f64, f64)> {
    pool.iter().map(|&h| (h, flown_margin(h, contacts, own, p))).collect()
}

/// Does heading `h` pass every cooperative partner in conflict on its latched
/// side? A partner the pair already passes the other way (at the present
/// heading) binds nothing: it or a third party has broken the side, and
/// holding to it would turn into the partner.
pub(super) fn keeps_partner_sides(
    h: f64,
    contacts: &[Contact],
    conflicts: &BTreeMap<Other, Conflict>,
    own: &Kinematics,
    p: &Params,
) -> bool {
    contacts.iter().all(|c| match conflicts.get(&c.other).map(|held| held.pass) {
        Some(pass) if pass != Pass::Either && passes_as(c, pass, own.psi, own.v, p) => passes_as(c, pass, h, own.v, p),
        _ => true,
    })
}

/// The only contact is a cooperative partner with a latched pass side.
pub(super) fn lone_partner(contacts: &[Contact], conflicts: &BTreeMap<Other, Conflict>) -> bool {
    match contacts {
        [c] => {
            c.cooperative && matches!(conflicts.get(&c.other).map(|held| held.pass), Some(Pass::Port | Pass::Starboard))
        }
        _ => false,
    }
}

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
