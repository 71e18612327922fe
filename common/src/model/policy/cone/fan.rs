//! Admissible headings (step 3) and the choice among them (step 5).

use crate::model::dynamics::Kinematics;
use crate::model::geometry::{velocity, wrap_angle, Vec2};
use crate::model::modes::Other;
use crate::model::params::Params;
use crate::model::policy::cone::contacts::{blocked_reach, clear_at};
use crate::model::policy::cone::flown::{flown_margin, FLOWN_SIDE_MARGIN};
use crate::model::policy::cone::headings::{cost, side_of};
use crate::model::policy::cone::memory::{Conflict, Pass, Side};
use crate::model::policy::cone::order::NearestFirst;
use crate::model::policy::cone::passing::passes_at;
use crate::model::policy::situation::Contact;
use std::cell::OnceCell;
use std::collections::BTreeMap;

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
/// every candidate clear of every contact.
/// `keep` is given each heading with its velocity, which is computed once
/// per heading, when first asked for.
pub(super) fn nearest_admissible(
    cands: &[f64],
    bearing: f64,
    keep: &dyn Fn(f64, Vec2) -> bool,
    contacts: &[Contact],
    conflicts: &BTreeMap<Other, Conflict>,
    speed: f64,
    p: &Params,
) -> (Option<f64>, Option<f64>) {
    let order = || NearestFirst::new(cands.iter().map(|&h| cost(h, bearing)));
    let velocities: Vec<OnceCell<Vec2>> = cands.iter().map(|_| OnceCell::new()).collect();
    let at = |i: usize| (cands[i], *velocities[i].get_or_init(|| velocity(speed, cands[i])));
    // A candidate that fails is tried with how far from it others surely fail
    // too ([`blocked_reach`]): the search skips them (the answer is the first to pass).
    let tried =
        |pass: bool, v: Vec2| if pass { Tried::Pass } else { Tried::Fail(blocked_reach(v, speed, contacts, p)) };
    let strict = first_per_side(order(), cands, bearing, &|i| {
        let (h, v) = at(i);
        tried(keep(h, v) && admissible(h, v, contacts, conflicts, p), v)
    });
    if strict != (None, None) {
        return strict;
    }
    first_per_side(order(), cands, bearing, &|i| {
        let (h, v) = at(i);
        tried(keep(h, v) && clear_of_all(v, contacts, p), v)
    })
}

/// A candidate's test: passed, or failed with the reach [rad] around it
/// within which every candidate fails it too (0: none known).
enum Tried {
    Pass,
    Fail(f64),
}

/// Per side of the bearing, the first candidate in `order` that passes
/// `test` (given its index); a candidate within a failed one's reach on its
/// side is not tried (it would fail).
fn first_per_side(
    order: impl Iterator<Item = usize>,
    cands: &[f64],
    bearing: f64,
    test: &dyn Fn(usize) -> Tried,
) -> (Option<f64>, Option<f64>) {
    let (mut right, mut left) = (None, None);
    // Per side, a failed candidate and its reach: the one whose reach ends farthest out.
    let (mut right_block, mut left_block) = ((bearing, 0.0), (bearing, 0.0));
    for i in order {
        let h = cands[i];
        let (slot, block) = match side_of(h, bearing) {
            Side::Right => (&mut right, &mut right_block),
            Side::Left => (&mut left, &mut left_block),
        };
        if slot.is_some() || wrap_angle(h - block.0).abs() < block.1 {
            continue;
        }
        match test(i) {
            Tried::Pass => {
                *slot = Some(h);
                if right.is_some() && left.is_some() {
                    break;
                }
            }
            Tried::Fail(reach) => {
                if cost(h, bearing) + reach > cost(block.0, bearing) + block.1 {
                    *block = (h, reach);
                }
            }
        }
    }
    (right, left)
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
