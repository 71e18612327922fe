//! What a run records as events: one enum, one spelling per kind, the same
//! string in `events.csv`, the MCAP log and `summary.json`.

use crate::model::named::named_enum;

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

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    #[test]
    fn every_kind_is_unique_and_snake_case() {
        let kinds: BTreeSet<&str> = EventKind::ALL.iter().map(|k| k.as_str()).collect();
        assert_eq!(kinds.len(), EventKind::ALL.len());
        for n in &kinds {
            assert!(n.chars().all(|c| c.is_ascii_lowercase() || c == '_'), "{n}");
        }
        assert_eq!(EventKind::parse("los_start"), Some(EventKind::LosStart));
    }
}
