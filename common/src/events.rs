//! What a run records as events and why a message is dropped: one enum each,
//! one spelling each, the same string in `events.csv`, the MCAP log and `summary.json`.

use serde::{Serialize, Serializer};
use std::collections::BTreeMap;
use std::fmt;

/// Declares a fieldless enum whose every variant has one stable snake_case name.
macro_rules! named_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident => $text:literal,)+ }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum $name {
            $($(#[$vmeta])* $variant,)+
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$variant,)+];

            /// The one spelling used in every output.
            pub fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)+
                }
            }

            /// The variant spelled `text`, if any.
            pub fn parse(text: &str) -> Option<$name> {
                $name::ALL.iter().copied().find(|v| v.as_str() == text)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl Serialize for $name {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.as_str())
            }
        }
    };
}

named_enum! {
    /// The `kind` column of `events.csv`.
    EventKind {
        /// The vehicle reached its goal and left the airspace.
        Arrived => "arrived",
        /// A pair entered `danger` (docs/MODEL.md §5).
        DangerEnter => "danger_enter",
        /// A pair entered `danger` closer than Theorem 1's `2 v / omega_max` (docs/MODEL.md §4).
        DangerEnterClose => "danger_enter_close",
        /// A pair left `danger` beyond `R_c_out`.
        DangerExit => "danger_exit",
        /// A neighbour in danger went stale or out of range: its pair dropped to safe.
        NeighbourForgotten => "neighbour_forgotten",
        /// Entry into `d < R_s` (docs/MODEL.md §6).
        LosStart => "los_start",
        LosEnd => "los_end",
        /// `d` below the wingspan.
        Collision => "collision",
        /// A state that disagreed with the truth: the truth went into the link instead.
        StateMismatch => "state_mismatch",
        /// No state by the end of its phase or tick: the truth went into the link instead.
        StateMissing => "state_missing",
        /// No command by the end of its phase or tick: the last one holds.
        CommandMissing => "command_missing",
        /// Realtime: a command that arrived after its tick had closed.
        CommandLate => "command_late",
        /// A non-finite command: rejected, the last one holds (docs/MODEL.md §2).
        CommandRejected => "command_rejected",
        AgentJoined => "agent_joined",
        /// A second claim of a live id.
        AgentRefused => "agent_refused",
        /// The agent's liveliness went away; its vehicle flies on its last command.
        AgentLeft => "agent_left",
    }
}

named_enum! {
    /// Why a message from the network was dropped (counted in `summary.json`'s `wire_dropped`).
    DropReason {
        /// Empty or undecodable payload.
        Malformed => "malformed",
        WrongVersion => "wrong_version",
        NonFinite => "non_finite",
        /// A key that is not one of the run's.
        BadKey => "bad_key",
        /// A well-formed message of a kind that has no business on its key.
        UnexpectedMessage => "unexpected_message",
        /// The id inside the message is not the id of its key.
        IdMismatch => "id_mismatch",
        /// An id that is not in the roster.
        UnknownId => "unknown_id",
        /// A message for another tick than the one being gathered, or one already past.
        StaleTick => "stale_tick",
        /// A tick beyond the run, or further ahead than a vehicle can be.
        FutureTick => "future_tick",
        /// A sim time that is not the time of the message's tick.
        InconsistentTime => "inconsistent_time",
        /// A message from a vehicle whose agent the world has not admitted.
        NotAdmitted => "not_admitted",
        /// Lockstep: an answer of the other phase of this tick.
        LateForItsPhase => "late_for_its_phase",
        /// A second answer from the same vehicle, or one nobody asked for.
        DuplicateOrUnasked => "duplicate_or_unasked",
        /// An agent's message before the run started.
        BeforeStart => "before_start",
        /// A payload larger than any message of a run: dropped unread.
        Oversize => "oversize",
        /// The process's inbound queue held its byte budget already (a flood).
        QueueFull => "queue_full",
    }
}

/// Counts of dropped messages, by reason.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct DropCounts(pub BTreeMap<DropReason, u64>);

impl DropCounts {
    pub fn count(&mut self, reason: DropReason) {
        self.add(reason, 1);
    }

    /// Counts `n` drops for `reason` (nothing is recorded for zero).
    pub fn add(&mut self, reason: DropReason, n: u64) {
        if n > 0 {
            *self.0.entry(reason).or_default() += n;
        }
    }

    pub fn get(&self, reason: DropReason) -> u64 {
        self.0.get(&reason).copied().unwrap_or(0)
    }

    pub fn total(&self) -> u64 {
        self.0.values().sum()
    }

    /// Adds every count of `other`.
    pub fn merge(&mut self, other: &DropCounts) {
        for (r, n) in &other.0 {
            *self.0.entry(*r).or_default() += n;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    #[test]
    fn every_name_is_unique_and_snake_case() {
        let kinds: BTreeSet<&str> = EventKind::ALL.iter().map(|k| k.as_str()).collect();
        let reasons: BTreeSet<&str> = DropReason::ALL.iter().map(|r| r.as_str()).collect();
        assert_eq!(kinds.len(), EventKind::ALL.len());
        assert_eq!(reasons.len(), DropReason::ALL.len());
        for n in kinds.iter().chain(&reasons) {
            assert!(n.chars().all(|c| c.is_ascii_lowercase() || c == '_'), "{n}");
        }
    }

    #[test]
    fn drop_counts_count_and_merge_by_reason() {
        let mut d = DropCounts::default();
        d.count(DropReason::StaleTick);
        d.count(DropReason::StaleTick);
        d.count(DropReason::Malformed);
        let mut e = DropCounts::default();
        e.count(DropReason::Malformed);
        d.merge(&e);
        assert_eq!(d.get(DropReason::StaleTick), 2);
        assert_eq!(d.get(DropReason::Malformed), 2);
        assert_eq!(d.get(DropReason::BadKey), 0);
        assert_eq!(d.total(), 4);
    }
}
