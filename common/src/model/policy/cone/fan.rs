//! Admissible headings (step 3) and the choice among them (step 5).

use crate::model::dynamics::Kinematics;
use crate::model::geometry::{velocity, wrap_angle, Vec2};
use crate::model::modes::Other;
use crate::model::params::Params;
use crate::model::policy::cone::contacts::{blocked_reach, clear_at};
use crate::model::policy::cone::flown::{flown_margin, FLOWN_SIDE_MARGIN};
use crate::model::policy::cone::headings::{cost, side_of, side_walks};
use crate::model::policy::cone::memory::{Conflict, Pass, Side};
use crate::model::policy::cone::order::NearestFirst;
use crate::model::policy::cone::passing::{pass_reach, passes_at};
use crate::model::policy::situation::Contact;
use std::collections::BTreeMap;

/// A filter on the fan's headings ahead of step 3's test (the turn-back
/// guard), with how far around a heading it refuses it surely refuses the
/// others too, for the search to skip them.
pub(super) trait Keep {
    fn keeps(&self, h: f64, own_v: Vec2) -> bool;
    /// 0 unless `h` is refused: then a reach [rad] within which every heading is.
    fn refused_reach(&self, _h: f64, _own_v: Vec2) -> f64 {
        0.0
    }
}

/// A plain filter, of no known reach.
impl<F: Fn(f64, Vec2) -> bool> Keep for F {
    fn keeps(&self, h: f64, own_v: Vec2) -> bool {
        self(h, own_v)
    }
}

/// Step 3: heading `h` (velocity `own_v`) is clear of every contact, and on
/// the latched side of every pair in conflict.
pub(super) fn admissible(
    h: f64,
    own_v: Vec2,
    contacts: &[Contact],
    conflicts: &BTreeMap<Other, Conflict>,
    p: &Params,
) -> bool {
    contacts.iter().all(|c| {
        clear_at(c, own_v, 0.0, p)
            && match conflicts.get(&c.other) {
                Some(held) => passes_at(c, held.pass, own_v, p) && (!p.cone_pass_turns || turns_as(held, h)),
                None => true,
            }
    })
}

/// Does heading `h` deviate in the pass side's world sense from the heading
/// the pair entered its conflict with (or along it)? Port to port, right of
/// it; starboard, left. Why: when both vehicles turn their velocities the
/// same world sense by `d`, the relative velocity `W = V_i - V_j` turns by
/// `d` and keeps its length; when they turn opposite senses, `W` changes by
/// `d J (V_i + V_j)`, which on a crossing is mostly along `-W`: the pair stops
/// closing without passing and settles side by side, each goal beyond the
/// other's track (the pass side's sign test alone allows both).
pub(super) fn turns_as(held: &Conflict, h: f64) -> bool {
    match held.pass {
        Pass::Port => wrap_angle(h - held.entry_psi) <= 0.0,
        Pass::Starboard => wrap_angle(h - held.entry_psi) >= 0.0,
        Pass::Either => true,
    }
}

/// The admissible candidates, in fan order. When the pass sides leave none,
/// safety comes before convention: every candidate clear of every contact.
/// (The law asks only for the nearest per side: [`nearest_admissible`].)
#[cfg(test)]
pub(super) fn admissible_candidates(
    cands: &[f64],
    contacts: &[Contact],
    conflicts: &BTreeMap<Other, Conflict>,
    speed: f64,
    p: &Params,
) -> Vec<f64> {
    let strict: Vec<f64> =
        cands.iter().copied().filter(|&h| admissible(h, velocity(speed, h), contacts, conflicts, p)).collect();
    if !strict.is_empty() {
        return strict;
    }
    cands.iter().copied().filter(|&h| clear_of_all(velocity(speed, h), contacts, p)).collect()
}

/// A heading of velocity `own_v` is clear of every contact, pass sides aside: step 5's fallback.
fn clear_of_all(own_v: Vec2, contacts: &[Contact], p: &Params) -> bool {
    contacts.iter().all(|c| clear_at(c, own_v, 0.0, p))
}

/// Per side of the bearing (right, left), the candidate of `cands` that
/// `keep` admits and is admissible, nearest the bearing: what `headings::nearest`
/// of each side of [`admissible_candidates`] over the kept candidates gives,
/// bit for bit, without testing the whole fan. The candidates are tried
/// nearest first (fan order on a tie), so a side's first success is its
/// nearest; when no side has one, the pass sides give way as there, to
/// every candidate clear of every contact. `cands` is laid out as
/// [`candidates`](super::headings::candidates) lays it out: each side is
/// walked from the bearing outwards ([`side_walks`]), or, where that is not
/// the order of the costs, sorted by cost.
pub(super) fn nearest_admissible(
    cands: &[f64],
    bearing: f64,
    keep: &dyn Keep,
    contacts: &[Contact],
    conflicts: &BTreeMap<Other, Conflict>,
    speed: f64,
    p: &Params,
) -> (Option<f64>, Option<f64>) {
    let walks = side_walks(cands, bearing, p);
    // Per side, its candidates nearest the bearing first: the fan's walks, else sorted by cost.
    let side_order = |side: Side| -> Box<dyn Iterator<Item = usize> + '_> {
        match (&walks, side) {
            (Some(w), Side::Right) => Box::new(w.right()),
            (Some(w), Side::Left) => Box::new(w.left()),
            (None, _) => Box::new(
                NearestFirst::new(cands.iter().map(|&h| cost(h, bearing)))
                    .filter(move |&i| side_of(cands[i], bearing) == side),
            ),
        }
    };
    let per_side = |test: &dyn Fn(usize) -> Tried| {
        let first = |side| first_on_side(side_order(side), cands, bearing, test);
        (first(Side::Right), first(Side::Left))
    };
    // A candidate that fails is tried with how far from it others surely fail
    // too ([`refused_reach`]): the search skips them (the answer is the first to
    // pass). With `held`, the pass sides are kept (step 3); without, only clear.
    let tried = |held: Option<&BTreeMap<Other, Conflict>>, i: usize| {
        let (h, v) = (cands[i], velocity(speed, cands[i]));
        let passes = keep.keeps(h, v)
            && match held {
                Some(conflicts) => admissible(h, v, contacts, conflicts, p),
                None => clear_of_all(v, contacts, p),
            };
        if passes {
            Tried::Pass
        } else {
            Tried::Fail(refused_reach(h, v, keep, contacts, held, speed, p))
        }
    };
    let strict = per_side(&|i| tried(Some(conflicts), i));
    if strict != (None, None) {
        return strict;
    }
    per_side(&|i| tried(None, i))
}

/// How far [rad] from a heading that failed the search's test the others
/// surely fail it too: the largest reach of the failures known sure — a
/// contact blocking it ([`blocked_reach`]), `keep` refusing it, and in the
/// strict pass (`conflicts` given) a pair passed on the wrong side ([`pass_reach`]).
fn refused_reach(
    h: f64,
    v: Vec2,
    keep: &dyn Keep,
    contacts: &[Contact],
    conflicts: Option<&BTreeMap<Other, Conflict>>,
    speed: f64,
    p: &Params,
) -> f64 {
    let sides = conflicts.map_or(0.0, |conflicts| {
        contacts
            .iter()
            .filter_map(|c| conflicts.get(&c.other).map(|held| pass_reach(c, held.pass, v, speed, p)))
            .fold(0.0, f64::max)
    });
    blocked_reach(v, speed, contacts, p).max(keep.refused_reach(h, v)).max(sides)
}

/// A candidate's test: passed, or failed with the reach [rad] around it
/// within which every candidate fails it too (0: none known).
enum Tried {
    Pass,
    Fail(f64),
}

/// The first candidate of one side in `order` (nearest the bearing first)
/// that passes `test` (given its index); a candidate within a failed one's
/// reach is not tried (it would fail).
fn first_on_side(
    order: impl Iterator<Item = usize>,
    cands: &[f64],
    bearing: f64,
    test: &dyn Fn(usize) -> Tried,
) -> Option<f64> {
    // A failed candidate and its reach: the one whose reach ends farthest out.
    let mut block = (bearing, 0.0);
    for i in order {
        let h = cands[i];
        if wrap_angle(h - block.0).abs() < block.1 {
            continue;
        }
        match test(i) {
            Tried::Pass => return Some(h),
            Tried::Fail(reach) => {
                if cost(h, bearing) + reach > cost(block.0, bearing) + block.1 {
                    block = (h, reach);
                }
            }
        }
    }
    None
}

/// Step 5: the heading to deviate to, with its side of the bearing: the
/// nearest-to-bearing heading (`nearest`, per side of the bearing, of the
/// admissible headings: [`nearest_admissible`]) of the side [`choose_side`]
/// keeps. `None` when nothing is admissible (deadlock).
pub(super) fn pick(
    (best_right, best_left): (Option<f64>, Option<f64>),
    bearing: f64,
    remembered: Option<Side>,
    contacts: &[Contact],
    own: &Kinematics,
    p: &Params,
) -> Option<(Side, f64)> {
    match (best_right, best_left) {
        (Some(r), Some(l)) => {
            let mut side = choose_side(cost(r, bearing), cost(l, bearing), remembered, p);
            if remembered.is_none() {
                // A fresh deviation: the side whose best heading is clearly better as flown.
                let (mr, ml) = (flown_margin(r, contacts, own, p), flown_margin(l, contacts, own, p));
                if side == Side::Right && ml > mr + FLOWN_SIDE_MARGIN {
                    side = Side::Left;
                } else if side == Side::Left && mr > ml + FLOWN_SIDE_MARGIN {
                    side = Side::Right;
                }
            }
            Some((side, if side == Side::Right { r } else { l }))
        }
        (Some(r), None) => Some((Side::Right, r)),
        (None, Some(l)) => Some((Side::Left, l)),
        (None, None) => None,
    }
}

/// The side to deviate to when both have an admissible heading, of costs `cr`
/// (right) and `cl` (left): hysteresis on the remembered side, so the vehicle
/// does not flap between near-equal sides; the rules of the air on a fresh deviation.
pub(super) fn choose_side(cr: f64, cl: f64, remembered: Option<Side>, p: &Params) -> Side {
    match remembered {
        // Hysteresis: switch only when the other side is better by the margin.
        Some(Side::Right) if cl + p.cone_switch_margin < cr => Side::Left,
        Some(Side::Right) => Side::Right,
        Some(Side::Left) if cr + p.cone_switch_margin < cl => Side::Right,
        Some(Side::Left) => Side::Left,
        // Fresh conflict: right unless left is nearer by the bias.
        None if cl + p.cone_right_bias < cr => Side::Left,
        None => Side::Right,
    }
}
