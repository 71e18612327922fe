//! Per-pair conflicts (step 4): entry, the credited partner, the turn-back guard, the exit.

use crate::model::dynamics::Kinematics;
use crate::model::geometry::{velocity, Vec2};
use crate::model::modes::Other;
use crate::model::params::Params;
use crate::model::policy::cone::contacts::{blocked_reach, clear_at, SURE_SHARE};
use crate::model::policy::cone::fan::Keep;
use crate::model::policy::cone::headings::cost;
use crate::model::policy::cone::memory::{Conflict, Pass};
use crate::model::policy::cone::passing::{latch_pass, passes_at};
use crate::model::policy::decision::{PairEvent, PairEventKind};
use crate::model::policy::situation::{forget_unseen, Contact};
use std::collections::BTreeMap;

/// How much wider than the separation the mission's heading must clear a
/// pair in conflict before the pair leaves [m]: without it the heading is
/// admissible for a tick, the mission law turns back, and the pair re-enters
/// (the mode flaps safe / danger under delay).
pub(super) const EXIT_MARGIN: f64 = 0.1;

/// Contact `c` of a pair in conflict as the law counts on it before it turns
/// back: a cooperative partner's velocity taken between its velocity at the
/// pair's entry ([`Conflict::entry_v`]) and its velocity now, so only part of
/// the partner's deviation is credited, the less the older its state.
///
/// Why: each vehicle of a pair sees the other's deviation a delay late. If
/// both take the whole deviation as lasting, both turn back together, meet
/// again a delay later and deviate again: a limit cycle of period about twice
/// the delay (the 30-degree crossing chattered so at 0.1 s, 13 mode switches
/// per encounter). The credit is whole up to [`CREDIT_ONSET`] heading-law time
/// constants `1 / K_psi` of age, where the heading's own lag still damps the
/// loop, and falls to [`MIN_CREDIT`] at one time constant.
pub(super) fn credited(c: &Contact, held: &Conflict, p: &Params) -> Contact {
    let lateness = ((c.age * p.k_heading - CREDIT_ONSET) / (1.0 - CREDIT_ONSET)).clamp(0.0, 1.0);
    let credit = 1.0 - (1.0 - MIN_CREDIT) * lateness;
    let (now, then) = (c.v.norm(), held.entry_v.norm());
    if !c.cooperative || credit >= 1.0 || now == 0.0 || then == 0.0 {
        return *c;
    }
    let mid = c.v / now * credit + held.entry_v / then * (1.0 - credit);
    if mid.norm() < 1e-9 {
        return *c;
    }
    Contact { v: mid * (now / mid.norm()), ..*c }
}

/// The age, in heading-law time constants, below which [`credited`] counts
/// the whole of a partner's deviation. Measured on the policy suite: at ages
/// up to 0.06 s (0.6 time constants) `cone` chatters nowhere (at most 3.3
/// switches per encounter) and the full credit keeps every attributable case.
pub(super) const CREDIT_ONSET: f64 = 0.6;

/// The share of a partner's deviation [`credited`] counts on at the oldest.
pub(super) const MIN_CREDIT: f64 = 0.5;

/// The turn-back guard: while exactly one pair is in conflict, a heading
/// nearer the bearing than the present one (turning back) must also be clear
/// of the partner as [`credited`]. Only turning back is guarded, so the law
/// never deviates further than without the guard; and only for a lone pair,
/// since with more parties in conflict turning back may be the way out of
/// the third.
pub(super) struct TurnBack<'a> {
    /// The present heading [rad].
    pub psi: f64,
    /// The goal bearing [rad].
    pub bearing: f64,
    /// Own speed [m/s], of the velocities the guard is given.
    pub speed: f64,
    /// Every contact, the lone partner as credited; `None`: no guard.
    pub credited: Option<&'a [Contact]>,
    pub p: &'a Params,
}

impl Keep for TurnBack<'_> {
    /// Is heading `h` (velocity `own_v`) allowed by the guard?
    fn keeps(&self, h: f64, own_v: Vec2) -> bool {
        match self.credited {
            Some(credited) if cost(h, self.bearing) < cost(self.psi, self.bearing) => {
                credited.iter().all(|c| clear_at(c, own_v, 0.0, self.p))
            }
            _ => true,
        }
    }

    /// How far from a refused `h` every heading is surely refused too: a
    /// credited contact surely blocks them ([`blocked_reach`]) and they stay
    /// nearer the bearing than `psi` ([`SURE_SHARE`] of the gap: the cost
    /// moves no faster than the heading). 0 when `h` is allowed, or nothing is sure.
    fn refused_reach(&self, h: f64, own_v: Vec2) -> f64 {
        let gap = cost(self.psi, self.bearing) - cost(h, self.bearing);
        match self.credited {
            Some(credited) if gap > 0.0 => blocked_reach(own_v, self.speed, credited, self.p).min(SURE_SHARE * gap),
            _ => 0.0,
        }
    }
}

/// Step 4: updates the per-pair conflicts (latched). A pair enters when it
/// blocks the mission's heading `mission`, with its pass side; it leaves once
/// that heading is admissible against it (clear by [`EXIT_MARGIN`] more than
/// the separation, and on its side), or when it is lost.
pub(super) fn update_conflicts(
    conflicts: &mut BTreeMap<Other, Conflict>,
    contacts: &[Contact],
    mission: f64,
    own: &Kinematics,
    p: &Params,
) -> Vec<PairEvent> {
    let speed = own.v;
    let own_v = own.velocity();
    let mut events = forget_unseen(conflicts, contacts);
    let close_limit = 2.0 * p.speed / p.omega_max;
    let mission_v = velocity(speed, mission);
    let old = std::mem::take(conflicts);
    for c in contacts {
        let w = own_v - c.v;
        match old.get(&c.other) {
            Some(&held) if leaves(&credited(c, &held, p), held.pass, mission_v, p) => {
                events.push(PairEvent { other: c.other, kind: PairEventKind::ExitDanger { distance: c.d } })
            }
            Some(&held) => {
                conflicts.insert(c.other, held);
            }
            None if !clear_at(c, mission_v, 0.0, p) => {
                conflicts.insert(c.other, Conflict { pass: latch_pass(c, w, p), entry_v: c.v, entry_psi: own.psi });
                events.push(PairEvent {
                    other: c.other,
                    kind: PairEventKind::EnterDanger { distance: c.d, close: c.d < close_limit },
                });
            }
            None => {}
        }
    }
    events
}

/// A pair in conflict leaves it: the mission's heading (own velocity
/// `mission_v` along it) clears contact `c` (as [`credited`]) by
/// [`EXIT_MARGIN`] more than the separation, on its side.
pub(super) fn leaves(c: &Contact, pass: Pass, mission_v: Vec2, p: &Params) -> bool {
    clear_at(c, mission_v, EXIT_MARGIN, p) && passes_at(c, pass, mission_v, p)
}
