//! Headings judged as flown: the flown margin, the choice among flown headings, deadlock.

use crate::model::dynamics::Kinematics;
use crate::model::geometry::{closest_approach, wrap_angle, Vec2};
use crate::model::params::Params;
use crate::model::policy::cone::arc::HeadingFlight;
use crate::model::policy::cone::contacts::{separation, SURE_SHARE};
use crate::model::policy::cone::memory::Side;
use crate::model::policy::situation::Contact;

/// How much a deadlocked heading must beat the other side's by to switch
/// sides [m] (the vehicles of a symmetric pair round differently; without a
/// width they could choose opposite world senses and turn into each other).
pub(super) const DEADLOCK_SIDE_MARGIN: f64 = 0.1;

/// Time step and number of steps of [`flown_margin`]'s turn phase [s]: 0.6 s,
/// long enough for the heading law to settle on any heading of the fan (a
/// full-rate turn of at most `omega_max cone_lookahead` = 0.3 s at the
/// defaults, then three time constants `1 / K_psi` of its linear tail).
pub(super) const FLOWN_DT: f64 = 0.02;
pub(super) const FLOWN_STEPS: u32 = 30;

/// The worst margin of heading `h` as it would be flown [m]: the vehicle
/// turns to `h` with the heading law (docs/MODEL.md §5's `sat(K_psi wrap(h - psi))`),
/// integrated on the unicycle (2), then flies straight; every contact holds
/// its velocity, as in Theorem 1's test. Over every contact at once, the least
/// distance less the separation kept from it, then the straight tail's miss
/// distance (19) less the separation (none beyond the horizon). Larger is better.
pub(super) fn flown_margin(h: f64, contacts: &[Contact], own: &Kinematics, p: &Params) -> f64 {
    flown_margin_below(h, contacts, own, p, f64::NEG_INFINITY)
}

/// [`flown_margin`], given up as soon as the path's margin so far falls
/// below `give_up`: then the margin so far, itself below `give_up` and no
/// smaller than the whole path's (a search that needs only headings at or
/// above `give_up` loses nothing by it).
pub(super) fn flown_margin_below(h: f64, contacts: &[Contact], own: &Kinematics, p: &Params, give_up: f64) -> f64 {
    fly(h, &mut Threats::new(contacts, p), own, p, give_up).margin
}

/// A flight of [`flown_margin_below`]: its margin, and when it was given up.
#[derive(Debug, Clone, Copy)]
pub(super) struct Flown {
    pub margin: f64,
    /// The time of the step at which the margin so far fell below
    /// `give_up` [s]; `None`: flown whole.
    pub given_up_at: Option<f64>,
}

/// One contact as a flight meets it.
#[derive(Debug, Clone, Copy)]
struct Threat {
    /// Own position less the contact's at t = 0 (the contact's `p`).
    p: Vec2,
    v: Vec2,
    /// [`separation`] from it.
    separation: f64,
    /// The least squared distance of the flight so far [m^2].
    closest: f64,
    /// A squared distance below which the margin may be below the flight's
    /// `give_up` [m^2]: `(give_up + separation + 1e-9)^2`, or below every
    /// distance where that sum is not positive.
    alarm: f64,
}

/// The contacts of one decision as its flights meet them, laid out once for
/// all of them. A flight keeps each contact's least squared distance: the
/// square root is monotone, so the least margin is
/// `min over contacts of sqrt(closest) - separation`, bit for bit, with one
/// root per contact and flight instead of one per step.
pub(super) struct Threats(Vec<Threat>);

impl Threats {
    pub(super) fn new(contacts: &[Contact], p: &Params) -> Self {
        let threat = |c: &Contact| Threat { p: c.p, v: c.v, separation: separation(c, p), closest: 0.0, alarm: 0.0 };
        Threats(contacts.iter().map(threat).collect())
    }

    /// Starts a flight that gives up below `give_up`.
    fn start(&mut self, give_up: f64) {
        for c in &mut self.0 {
            c.closest = f64::INFINITY;
            let reach = give_up + c.separation + 1e-9;
            c.alarm = if reach > 0.0 { reach * reach } else { f64::NEG_INFINITY };
        }
    }

    /// Meets every contact at time `t` with own displacement `q` (own less a
    /// contact is then `q + p - v t`): whether some least squared distance so
    /// far sounds the alarm, which it must for the margin so far to be below
    /// `give_up`.
    #[inline]
    fn meet(&mut self, q: Vec2, t: f64) -> bool {
        let mut alarm = false;
        for c in &mut self.0 {
            let d2 = (q + c.p - c.v * t).norm_squared();
            c.closest = c.closest.min(d2);
            alarm |= c.closest < c.alarm;
        }
        alarm
    }

    /// The least margin so far [m].
    fn worst(&self) -> f64 {
        self.0.iter().map(|c| c.closest.sqrt() - c.separation).fold(f64::INFINITY, f64::min)
    }
}

/// [`flown_margin_below`] over laid-out contacts, with when it gave up.
pub(super) fn fly(h: f64, threats: &mut Threats, own: &Kinematics, p: &Params, give_up: f64) -> Flown {
    let mut flight = HeadingFlight::new(h, own, p);
    threats.start(give_up);
    // Judged from the first step on, as every flight moves before it gives up.
    threats.meet(Vec2::zeros(), 0.0);
    for i in 1..=FLOWN_STEPS {
        flight.step(FLOWN_DT);
        let t = FLOWN_DT * f64::from(i);
        if threats.meet(flight.displacement(), t) {
            let worst = threats.worst();
            if worst < give_up {
                return Flown { margin: worst, given_up_at: Some(t) };
            }
        }
    }
    let t0 = FLOWN_DT * f64::from(FLOWN_STEPS);
    let (q, v) = (flight.displacement(), flight.velocity());
    let tail = threats
        .0
        .iter()
        .map(|c| {
            let a = closest_approach(q + c.p - c.v * t0, v - c.v);
            match a.t_star {
                Some(t) if t + t0 > p.horizon => f64::INFINITY,
                _ => a.miss - c.separation,
            }
        })
        .fold(f64::INFINITY, f64::min);
    Flown { margin: threats.worst().min(tail), given_up_at: None }
}

/// How far [rad] from heading `h`, given up at time `t` with margin so far
/// `r` below `level`, every heading of the fan surely falls below `level`
/// too when flown (0 when nothing is sure).
///
/// Why it is sure: two flights of the heading law towards `h` and `h'` from
/// one state keep their headings within `|h - h'|` of each other (each step
/// moves the heading difference to a convex combination of itself and
/// `h - h'` while `K_psi FLOWN_DT <= 1`, with no wrap between the two while
/// the fan spans less than a quarter turn either side), so by time `t` their
/// positions are at most `v t |h - h'|` apart, and so are their distances to
/// each contact, which moves the same in both. The flight to `h'` has then
/// come within `r + v t |h - h'|` of its separation: below `level` for a turn
/// of less than `(level - r) / (v t)`. [`SURE_SHARE`] of it leaves a tenth
/// of the gap.
pub(super) fn short_reach(r: f64, t: f64, level: f64, own: &Kinematics, p: &Params) -> f64 {
    let (reach, _) = super::headings::fan_size(p);
    let contracts = p.k_heading * FLOWN_DT <= 1.0 && p.k_heading >= 0.0;
    let gap = level - r;
    if !(contracts && reach < std::f64::consts::FRAC_PI_2 && own.v > 0.0 && t > 0.0 && gap > 1e-9 * (1.0 + level.abs()))
    {
        return 0.0;
    }
    SURE_SHARE * gap / (own.v * t)
}

/// How much larger the other side's flown margin must be for a fresh
/// deviation to leave the rules of the air's side [m]. Measured on the
/// suite's intruder crossing: passing behind a straight intruder keeps 1.12 m
/// at zero delay and loses R_s from 0.04 s on, passing ahead keeps R_s.
pub(super) const FLOWN_SIDE_MARGIN: f64 = 0.1;

/// How much better as flown a heading must be to replace the chosen one in
/// [`rescue`], and how near the best flown margin the replacement must come
/// unless it is clear as flown [m] (the same width as [`FLOWN_SIDE_MARGIN`]).
pub(super) const RESCUE_MARGIN: f64 = 0.1;

/// The heading of `scored` (headings with their flown margins) that replaces `start` (heading, flown margin): none
/// unless the pool's best flown margin beats `start`'s by [`RESCUE_MARGIN`];
/// then, of the headings clear as flown (or, if none, within the margin of the
/// best), the nearest to `start`: the least departure from the law's choice.
/// Every test is even under a mirror image; an exact tie goes to the first in
/// fan order (the right).
pub(super) fn best_as_flown(start: (f64, f64), scored: &[(f64, f64)]) -> (f64, f64) {
    let top = scored.iter().map(|s| s.1).fold(f64::NEG_INFINITY, f64::max);
    if top <= start.1 + RESCUE_MARGIN {
        return start;
    }
    let floor = (top - RESCUE_MARGIN).min(0.0);
    let turn = |h: f64| wrap_angle(h - start.0).abs();
    let mut best = start;
    let mut found = false;
    for &(h, m) in scored {
        if m >= floor && (!found || turn(h) < turn(best.0)) {
            best = (h, m);
            found = true;
        }
    }
    best
}

/// Deadlock: nothing reachable is clear. Fly the least bad heading, the one
/// whose flown margin ([`flown_margin`]) is largest, on the side already taken (right if
/// none) unless the other side's best is better by [`DEADLOCK_SIDE_MARGIN`];
/// on a head-on pair that is the full-rate turn to the right both vehicles
/// make, the maneuver of the feasibility limit.
pub(super) fn deadlock_heading(
    cands: &[f64],
    contacts: &[Contact],
    side: &mut Option<Side>,
    own: &Kinematics,
    p: &Params,
) -> f64 {
    // The contacts laid out once for every heading flown.
    let mut threats = Threats::new(contacts, p);
    let mut best = |want: Side| -> Option<(f64, f64)> {
        let mut best: Option<(f64, f64)> = None;
        for &h in cands {
            let s = if wrap_angle(h - own.psi) > 0.0 { Side::Left } else { Side::Right };
            if s != want {
                continue;
            }
            // A heading below the side's best so far cannot win: cut its flight short.
            let m = fly(h, &mut threats, own, p, best.map_or(f64::NEG_INFINITY, |b| b.1)).margin;
            // Strictly greater: the outermost heading of the side (first in fan order on the right) wins a tie.
            let outer_first =
                if want == Side::Right { best.is_none_or(|b| m > b.1) } else { best.is_none_or(|b| m >= b.1) };
            if outer_first {
                best = Some((h, m));
            }
        }
        best
    };
    let kept = *side.get_or_insert(Side::Right);
    let other = if kept == Side::Right { Side::Left } else { Side::Right };
    match (best(kept), best(other)) {
        (Some(k), Some(o)) if o.1 > k.1 + DEADLOCK_SIDE_MARGIN => {
            *side = Some(other);
            o.0
        }
        (Some(k), _) => k.0,
        (None, Some(o)) => {
            *side = Some(other);
            o.0
        }
        (None, None) => own.psi,
    }
}
