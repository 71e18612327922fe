//! The rescue (step 6) and its search of the fan as flown: outward from the
//! chosen heading first (the usual answer is near it), the whole fan only
//! when that cannot decide; each heading flown only as far as a query needs
//! and never twice, and a heading that cannot matter given up part way. The
//! law's hot spot (301 headings of 30 steps each at the defaults); the result
//! is [`best_as_flown`]'s on the whole margins, bit for bit (tested).

use crate::model::dynamics::Kinematics;
use crate::model::geometry::{velocity, wrap_angle};
use crate::model::modes::Other;
use crate::model::params::Params;
use crate::model::policy::cone::fan::turns_as;
use crate::model::policy::cone::flown::{best_as_flown, flown_margin, fly, short_reach, Threats, RESCUE_MARGIN};
use crate::model::policy::cone::memory::{Conflict, Pass};
use crate::model::policy::cone::order::NearestFirst;
use crate::model::policy::cone::passing::passes_at;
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
    let (now_v, h_v) = (velocity(own.v, own.psi), velocity(own.v, h));
    contacts.iter().all(|c| match conflicts.get(&c.other) {
        Some(held) if held.pass != Pass::Either && passes_at(c, held.pass, now_v, p) => {
            passes_at(c, held.pass, h_v, p) && (!p.cone_pass_turns || turns_as(held, h))
        }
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

/// What is known of one heading's flown margin.
#[derive(Debug, Clone, Copy)]
enum Known {
    Unflown,
    /// The whole margin.
    Whole(f64),
    /// A flight given up: the margin so far, no smaller than the whole one,
    /// and the time it was given up at [s].
    Below(f64, f64),
}

/// The fan `cands` with the flown margins found so far.
pub(super) struct FlownFan<'a> {
    cands: &'a [f64],
    threats: Threats,
    own: &'a Kinematics,
    p: &'a Params,
    known: Vec<Known>,
}

impl<'a> FlownFan<'a> {
    pub(super) fn new(cands: &'a [f64], contacts: &'a [Contact], own: &'a Kinematics, p: &'a Params) -> Self {
        FlownFan { cands, threats: Threats::new(contacts, p), own, p, known: vec![Known::Unflown; cands.len()] }
    }

    /// [`flown_margin_below`] of candidate `i`, flown at most as far as any
    /// query so far needed: a kept value answers every query it answers
    /// (the whole margin; or a margin so far already below `give_up`).
    fn margin(&mut self, i: usize, give_up: f64) -> f64 {
        match self.known[i] {
            Known::Whole(m) => m,
            Known::Below(r, _) if r < give_up => r,
            _ => {
                let flown = fly(self.cands[i], &mut self.threats, self.own, self.p, give_up);
                self.known[i] = match flown.given_up_at {
                    Some(t) => Known::Below(flown.margin, t),
                    None => Known::Whole(flown.margin),
                };
                flown.margin
            }
        }
    }

    /// [`best_as_flown`] of `start` over the candidates `keep` admits, bit
    /// for bit: first by [`FlownFan::nearest_clear`], else over the whole fan.
    pub(super) fn best(&mut self, start: (f64, f64), keep: &dyn Fn(f64) -> bool) -> (f64, f64) {
        self.nearest_clear(start, keep).unwrap_or_else(|| self.best_of_all(start, keep))
    }

    /// The usual answer without flying the whole fan. When `start` is short
    /// (margin < 0) and some kept heading is clear by [`RESCUE_MARGIN`], the
    /// top beats `start` and [`best_as_flown`]'s floor is 0: its answer is
    /// the kept heading clear as flown that turns least from `start` (first
    /// in fan order on a tie). Walking the kept headings by that order, each
    /// flown only until it falls short, finds it; then one clear by the
    /// margin is looked for, anywhere. `None` when either is missing: the
    /// floor may then be below 0, and only the whole fan can tell.
    fn nearest_clear(&mut self, start: (f64, f64), keep: &dyn Fn(f64) -> bool) -> Option<(f64, f64)> {
        if start.1 >= 0.0 {
            return None;
        }
        let order = NearestFirst::new(self.cands.iter().map(|&h| wrap_angle(h - start.0).abs()));
        let mut nearest: Option<(f64, f64)> = None;
        // Per side of `start`, the last heading given up: (heading, margin so far, time).
        let mut short: [Option<(f64, f64, f64)>; 2] = [None; 2];
        for i in order.filter(|&i| keep(self.cands[i])) {
            let h = self.cands[i];
            let level = if nearest.is_none() { 0.0 } else { RESCUE_MARGIN };
            let side = usize::from(wrap_angle(h - start.0) > 0.0);
            // Surely below this query's level, as a heading near one given up: neither
            // the nearest clear nor clear by the margin, so not flown ([`short_reach`]).
            if short[side].is_some_and(|(b, r, t)| wrap_angle(h - b).abs() < short_reach(r, t, level, self.own, self.p))
            {
                continue;
            }
            match nearest {
                None => {
                    let m = self.margin(i, 0.0);
                    if m >= 0.0 {
                        nearest = Some((self.cands[i], m));
                    }
                }
                // Headings before the nearest were short: only those after it can be clear by the margin.
                Some(_) => {
                    self.margin(i, RESCUE_MARGIN);
                }
            }
            if let Known::Below(r, t) = self.known[i] {
                short[side] = Some((h, r, t));
            }
            if let Some(found) = nearest {
                if matches!(self.known[i], Known::Whole(m) if m >= RESCUE_MARGIN) {
                    return Some(found);
                }
            }
        }
        None
    }

    /// [`best_as_flown`] of `start` over the kept candidates, each flown until it cannot matter.
    ///
    /// Why giving up is exact: [`best_as_flown`] uses a margin only as the
    /// top (to beat `start` by [`RESCUE_MARGIN`]) or against the floor
    /// `min(top - RESCUE_MARGIN, 0)`. With `known` the largest of `start`'s
    /// margin and the whole margins found, a heading whose margin so far is
    /// below `min(known - RESCUE_MARGIN, 0)` is below that floor whenever the
    /// top beats `start`, and below the top: it can be neither. A later pass
    /// over more headings starts from this pass's result, whose floor is no
    /// lower, so what was given up stays irrelevant there too.
    fn best_of_all(&mut self, start: (f64, f64), keep: &dyn Fn(f64) -> bool) -> (f64, f64) {
        let mut known = start.1;
        let mut scored = Vec::with_capacity(self.cands.len());
        for i in 0..self.cands.len() {
            let h = self.cands[i];
            if !keep(h) {
                continue;
            }
            let margin = self.margin(i, (known - RESCUE_MARGIN).min(0.0));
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
