//! The long way round (step 6b): a vehicle flying away from its goal beside
//! a lone partner turns to its goal through the turn away from the partner.
//!
//! Why: the heading law turns the short way to any heading (`wrap(h - psi)`),
//! and every test of the fan judges headings so. Two vehicles of a shallow
//! or near head-on crossing can settle side by side after their deviations,
//! each goal beyond the other's track (`train-crossing-82`: 2.7 times the
//! direct path, flown past both goals). The goal's heading is then clear by
//! Theorem 1's straight-line test, but the short turn to it crosses the
//! partner, so the rescue keeps the pair parallel, flying away from both
//! goals for as long as neither gives. The way out is a turn of more than a
//! half turn the other way, behind the partner, which no heading of the fan
//! is. One vehicle of the pair makes it, the one that passes behind by the
//! rules of the air ([`gives_way`]), while the other flies on.

use crate::model::dynamics::Kinematics;
use crate::model::geometry::{wrap_angle, Vec2};
use crate::model::modes::Other;
use crate::model::params::Params;
use crate::model::policy::cone::flown::flown_margin;
use crate::model::policy::cone::headings::fan_size;
use crate::model::policy::cone::memory::{Conflict, Pass, Side};
use crate::model::policy::situation::Contact;
use std::collections::BTreeMap;

/// The heading to fly the long way round, and its turn's sense, or `None`.
/// `held` is the sense of a turn already under way: it
/// goes on while its heading stays clear as flown and the bearing has not
/// yet come within the fan on its side. A new one starts only when this
/// vehicle flies away from its goal beside a lone cooperative partner in
/// conflict that it gives way to, the pair not closing, the goal farther
/// than a turn's diameter, the short way's heading (`short`, the fan's
/// nearest to the bearing) short as flown and the long way's not.
pub(super) fn long_way(
    held: Option<Side>,
    own: &Kinematics,
    target: Vec2,
    short: f64,
    contacts: &[Contact],
    conflicts: &BTreeMap<Other, Conflict>,
    p: &Params,
) -> Option<(f64, Side)> {
    let (reach, _) = fan_size(p);
    let to_goal = target - own.position();
    let bearing = to_goal.y.atan2(to_goal.x);
    let sign = |sense: Side| if sense == Side::Left { 1.0 } else { -1.0 };
    let edge = |sense: Side| wrap_angle(own.psi + sign(sense) * reach);
    let clear_as_flown = |h: f64| flown_margin(h, contacts, own, p) >= 0.0;
    if let Some(sense) = held {
        // Done once the bearing lies within the fan on the turn's side: the short way is now this way.
        let ahead = wrap_angle(bearing - own.psi) * sign(sense);
        let heading = edge(sense);
        return (!(0.0..=reach).contains(&ahead) && clear_as_flown(heading)).then_some((heading, sense));
    }
    let own_v = own.velocity();
    let far = to_goal.norm() >= 2.0 * own.v / p.omega_max;
    if own_v.dot(&to_goal) >= 0.0 || !far {
        return None;
    }
    let partner = lone_partner_given_way(contacts, conflicts, own_v)?;
    // Away from the partner: left when it is on the right.
    let sense = if own_v.perp(&(-partner.p)) < 0.0 { Side::Left } else { Side::Right };
    let heading = edge(sense);
    (!clear_as_flown(short) && clear_as_flown(heading)).then_some((heading, sense))
}

/// The only cooperative contact, in conflict, not closing, when this vehicle
/// (velocity `own_v`) is the one of the pair that gives way to it.
fn lone_partner_given_way<'a>(
    contacts: &'a [Contact],
    conflicts: &BTreeMap<Other, Conflict>,
    own_v: Vec2,
) -> Option<&'a Contact> {
    let mut partners = contacts.iter().filter(|c| c.cooperative);
    let (c, None) = (partners.next()?, partners.next()) else {
        return None;
    };
    let opening = c.p.dot(&(own_v - c.v)) >= 0.0;
    let yields = conflicts.get(&c.other).is_some_and(|held| gives_way(c, held.pass, own_v));
    (opening && yields).then_some(c)
}

/// Is this vehicle the one of the pair that passes behind? The rules of the
/// air's converging case, "the one that has the other on its right passes
/// behind it" (port to port; the mirror for starboard), judged about the
/// pair's common direction `own_v + V_j` rather than each own heading: `L`
/// changes sign between the two views and the sum does not, so exactly one
/// of two side-by-side vehicles gives way, both computing it without talking.
fn gives_way(c: &Contact, pass: Pass, own_v: Vec2) -> bool {
    let side = (own_v + c.v).perp(&(-c.p));
    match pass {
        // The other on the right (`along x L < 0`) passes behind it.
        Pass::Port => side < 0.0,
        Pass::Starboard => side > 0.0,
        Pass::Either => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::velocity;
    use crate::model::policy::cone::contacts::vehicle_contact;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    /// Own velocity along `h` at 5 m/s.
    fn along(h: f64) -> Vec2 {
        velocity(5.0, h)
    }

    fn partner(p: Vec2, v: Vec2) -> Contact {
        vehicle_contact(p, v, true)
    }

    proptest! {
        /// Of two vehicles, exactly one gives way on either pass side
        /// (unless exactly on the line of the pair's common direction).
        #[test]
        fn exactly_one_of_a_pair_gives_way(
            (x, y) in (-3.0..3.0f64, -3.0..3.0f64),
            (a, b) in (-PI..PI, -PI..PI),
            starboard in proptest::bool::ANY,
        ) {
            let pass = if starboard { Pass::Starboard } else { Pass::Port };
            let (va, vb) = (along(a), along(b));
            // `l` runs from a to b; each sees the other at `p = own - other`.
            let l = Vec2::new(x, y);
            prop_assume!((va + vb).norm() > 1e-3 && (va + vb).perp(&l).abs() > 1e-9);
            prop_assert!(gives_way(&partner(-l, vb), pass, va) != gives_way(&partner(l, va), pass, vb));
        }
    }

    /// Flying west side by side, the partner 2 m to the north (on the right),
    /// port to port; the goal north-east, beyond the partner's track.
    fn side_by_side() -> (Kinematics, Vec2, Vec<Contact>, BTreeMap<Other, Conflict>) {
        let own = Kinematics { x: 0.0, y: 0.0, psi: PI, v: 5.0 };
        let c = partner(Vec2::new(0.0, -2.0), along(PI - 0.05));
        let held = BTreeMap::from([(c.other, Conflict { pass: Pass::Port, entry_v: c.v, entry_psi: PI })]);
        (own, Vec2::new(3.0, 6.0), vec![c], held)
    }

    #[test]
    fn side_by_side_flying_away_the_give_way_turns_the_long_way_away_from_its_partner() {
        let p = Params::default();
        let (own, goal, contacts, held) = side_by_side();
        // The short way to the goal (right, north-east) turns into the partner.
        let short = wrap_angle(PI - fan_size(&p).0);
        assert!(flown_margin(short, &contacts, &own, &p) < 0.0);
        let (heading, sense) = long_way(None, &own, goal, short, &contacts, &held, &p).expect("a long way round");
        assert_eq!(sense, Side::Left, "away from the partner on the right");
        assert!(wrap_angle(heading - own.psi) > 1.0);
        // Held, it goes on while the bearing is behind; it ends once the bearing is within the fan on its side.
        assert!(long_way(Some(Side::Left), &own, goal, short, &contacts, &held, &p).is_some());
        let south = Kinematics { psi: -1.6, ..own };
        assert!(long_way(Some(Side::Left), &south, goal, short, &contacts, &held, &p).is_some());
        let turned = Kinematics { psi: 0.5, ..own };
        assert!(long_way(Some(Side::Left), &turned, goal, short, &contacts, &held, &p).is_none());
    }

    #[test]
    fn the_long_way_is_only_the_give_ways_and_only_flying_away() {
        let p = Params::default();
        let (own, goal, contacts, held) = side_by_side();
        let short = wrap_angle(PI - fan_size(&p).0);
        // Starboard to starboard the partner gives way, not this vehicle.
        let starboard: BTreeMap<Other, Conflict> =
            held.iter().map(|(k, c)| (*k, Conflict { pass: Pass::Starboard, ..*c })).collect();
        assert!(long_way(None, &own, goal, short, &contacts, &starboard, &p).is_none());
        // Not in conflict with it: no agreed roles.
        assert!(long_way(None, &own, goal, short, &contacts, &BTreeMap::new(), &p).is_none());
        // Towards the goal: the fan's own business.
        assert!(long_way(None, &own, Vec2::new(-8.0, 3.0), short, &contacts, &held, &p).is_none());
        // A goal within a turn's diameter is not judged.
        assert!(long_way(None, &own, Vec2::new(0.5, 1.0), short, &contacts, &held, &p).is_none());
        // With a second partner in view, no roles either.
        let mut two = contacts.clone();
        two.push(Contact { other: Other::Vehicle(2), ..partner(Vec2::new(0.0, 2.5), along(PI)) });
        assert!(long_way(None, &own, goal, short, &two, &held, &p).is_none());
    }
}
