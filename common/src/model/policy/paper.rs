//! The paper's law: per-pair modes with the conflict buffer (4.2), the latched
//! emergency maneuver (23) with `rho` from (26), and the influence-weighted sum (30)–(31).

use crate::model::dynamics::Command;
use crate::model::geometry::{gamma, is_clear, wrap_angle};
use crate::model::modes::{step_pair, Latched, Mode, Other, Transition};
use crate::model::params::{Influence, Params};
use crate::model::policy::decision::{Decision, PairEvent, PairEventKind};
use crate::model::policy::mission::mission_omega;
use crate::model::policy::situation::{contacts, forget_unseen, Contact, Memory, Policy, Situation};
use std::f64::consts::FRAC_PI_4;

/// (30): `k = ((R_c^a - d) / (R_c^a - R_s))^2` clipped to [0, 1]; then (31)
/// normalised so the weights sum to 1 (equal weights when every `k` is 0), or
/// as printed (`influence = "literal"`).
pub fn influence_weights(distances: &[f64], params: &Params) -> Vec<f64> {
    let k: Vec<f64> = distances
        .iter()
        .map(|&d| {
            if d >= params.r_influence {
                0.0
            } else if d <= params.r_safe {
                1.0
            } else {
                ((params.r_influence - d) / (params.r_influence - params.r_safe)).powi(2)
            }
        })
        .collect();
    match params.influence {
        Influence::Literal => k,
        Influence::Normalized => {
            let sum: f64 = k.iter().sum();
            if sum > 0.0 {
                k.iter().map(|x| x / sum).collect()
            } else {
                vec![1.0 / k.len() as f64; k.len()]
            }
        }
    }
}

/// Steps every pair's mode machine and returns the active maneuvers
/// `(distance, latched)` plus the pair events of this tick.
pub(crate) fn step_pairs(
    s: &Situation<'_>,
    memory: &mut Memory,
    contacts: &[Contact],
) -> (Vec<(f64, Latched)>, Vec<PairEvent>) {
    let p = s.params;
    let mut events = forget_unseen(&mut memory.pairs, contacts);
    let close_limit = 2.0 * p.speed / p.omega_max;
    let mut active = Vec::new();
    let own_v = s.own.velocity();
    for c in contacts {
        // `W = V_i - V_j`; `rho` of (26): -1 for the smaller id of a cooperative
        // pair and for every non-cooperative neighbour, +1 for the larger id.
        let w = own_v - c.v;
        let rho = match c.other {
            Other::Vehicle(j) if c.cooperative && s.id > j => 1.0,
            _ => -1.0,
        };
        let clear = is_clear(c.p, w, p.r_safe + c.radius, p.horizon);
        let current = memory.pairs.get(&c.other).copied();
        let (next, transition) = step_pair(current, c.d, clear, p.r_conflict_in, p.r_conflict_out, || {
            // (23) with rho of (26), gamma from the values at entry (docs/MODEL.md §5).
            let u = wrap_angle(FRAC_PI_4 + rho * gamma(c.p, w, p.gamma_reference));
            Latched { target_heading: wrap_angle(s.own.psi + u) }
        });
        match transition {
            Transition::Entered => events.push(PairEvent {
                other: c.other,
                kind: PairEventKind::EnterDanger { distance: c.d, close: c.d < close_limit },
            }),
            Transition::Exited => {
                events.push(PairEvent { other: c.other, kind: PairEventKind::ExitDanger { distance: c.d } })
            }
            Transition::Stay => {}
        }
        match next {
            Some(l) => {
                memory.pairs.insert(c.other, l);
                active.push((c.d, l));
            }
            None => {
                memory.pairs.remove(&c.other);
            }
        }
    }
    (active, events)
}

/// `paper`: docs/MODEL.md §4–5 exactly.
pub struct PaperPolicy;

impl Policy for PaperPolicy {
    fn decide(&self, s: &Situation<'_>, memory: &mut Memory) -> Decision {
        let p = s.params;
        let contacts = contacts(s);
        let (active, events) = step_pairs(s, memory, &contacts);
        let (omega, mode) = if active.is_empty() {
            (mission_omega(s), Mode::Safe)
        } else {
            let distances: Vec<f64> = active.iter().map(|(d, _)| *d).collect();
            let weights = influence_weights(&distances, p);
            let u: f64 =
                active.iter().zip(&weights).map(|((_, l), w)| w * wrap_angle(l.target_heading - s.own.psi)).sum();
            ((p.k_heading * u).clamp(-p.omega_max, p.omega_max), Mode::Danger)
        };
        Decision { command: Command { omega, v: p.speed }, mode, events }
    }
}
