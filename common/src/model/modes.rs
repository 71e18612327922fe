//! The per-pair mode machine with the conflict buffer (4.2).

use serde::{Deserialize, Serialize};

/// A vehicle's (or a pair's) mode (section 2.2 of the paper).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Mode {
    /// The mission law steers.
    #[default]
    Safe,
    /// An emergency maneuver shields the mission.
    Danger,
}

impl Mode {
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Safe => "safe",
            Mode::Danger => "danger",
        }
    }

    /// The mode spelled `text` (`safe` or `danger`), if any.
    pub fn parse(text: &str) -> Option<Mode> {
        [Mode::Safe, Mode::Danger].into_iter().find(|m| m.as_str() == text)
    }
}

/// The other party of a pair: a vehicle (by id) or a static obstacle (by index).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Other {
    Vehicle(u32),
    Obstacle(u32),
}

impl std::fmt::Display for Other {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Other::Vehicle(id) => write!(f, "{id}"),
            Other::Obstacle(i) => write!(f, "obstacle{i}"),
        }
    }
}

/// A pair in danger: the maneuver latched at entry (23).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Latched {
    /// `psi_target = psi_i(entry) + u` [rad].
    pub target_heading: f64,
}

/// What one step of the machine did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transition {
    Stay,
    Entered,
    Exited,
}

/// One step of the machine for a pair at distance `d`.
/// `safe -> danger` when `d < R_c_in` and the pair is not clear (Remark 2);
/// `danger -> safe` only when `d > R_c_out`; in between nothing changes (the buffer).
/// `latch` is called once, on entry, to fix the maneuver.
pub fn step_pair(
    current: Option<Latched>,
    d: f64,
    clear: bool,
    r_conflict_in: f64,
    r_conflict_out: f64,
    latch: impl FnOnce() -> Latched,
) -> (Option<Latched>, Transition) {
    match current {
        None if d < r_conflict_in && !clear => (Some(latch()), Transition::Entered),
        None => (None, Transition::Stay),
        Some(_) if d > r_conflict_out => (None, Transition::Exited),
        Some(l) => (Some(l), Transition::Stay),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Inside the buffer band the mode never changes, whatever the clear test says.
        #[test]
        fn no_switch_inside_the_buffer(ds in proptest::collection::vec(1.5..=2.0f64, 1..50),
                                       clears in proptest::collection::vec(any::<bool>(), 50),
                                       start_danger in any::<bool>()) {
            let mut state = if start_danger { Some(Latched { target_heading: 0.7 }) } else { None };
            for (k, d) in ds.iter().enumerate() {
                let (next, tr) = step_pair(state, *d, clears[k], 1.5, 2.0, || Latched { target_heading: 9.0 });
                prop_assert_eq!(tr, Transition::Stay);
                prop_assert_eq!(next, state);
                state = next;
            }
        }
    }

    #[test]
    fn latches_at_entry_and_holds() {
        let mut calls = 0;
        let (s, tr) = step_pair(None, 1.4, false, 1.5, 2.0, || {
            calls += 1;
            Latched { target_heading: 0.5 }
        });
        assert_eq!(tr, Transition::Entered);
        assert_eq!(calls, 1);
        // Later steps keep the latched target even though a new latch would differ.
        let (s2, tr2) = step_pair(s, 1.2, false, 1.5, 2.0, || Latched { target_heading: -3.0 });
        assert_eq!((s2, tr2), (Some(Latched { target_heading: 0.5 }), Transition::Stay));
        let (s3, tr3) = step_pair(s2, 2.01, true, 1.5, 2.0, || unreachable!());
        assert_eq!((s3, tr3), (None, Transition::Exited));
        // A clear pair inside R_c_in does not enter (Remark 2).
        assert_eq!(step_pair(None, 1.0, true, 1.5, 2.0, || unreachable!()).1, Transition::Stay);
    }
}
