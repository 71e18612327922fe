//! Why a message from the network was dropped, and the counts by reason
//! (`summary.json`'s `wire_dropped`, the agents' logs).

use crate::model::named::named_enum;
use serde::Serialize;
use std::collections::BTreeMap;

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
        /// Lockstep: an answer of this tick that is not its `StepReply` (a
        /// lone state or command, as a realtime agent sends).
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
    fn every_reason_is_unique_and_snake_case() {
        let reasons: BTreeSet<&str> = DropReason::ALL.iter().map(|r| r.as_str()).collect();
        assert_eq!(reasons.len(), DropReason::ALL.len());
        for n in &reasons {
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
