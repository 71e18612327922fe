//! What a policy decides for one tick: the command, the mode, and what happened to its pairs.

use crate::model::dynamics::Command;
use crate::model::modes::{Mode, Other};
use serde::{Deserialize, Serialize};

/// What happened to one of an agent's pairs this tick.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum PairEventKind {
    /// `safe -> danger`; `close` when the distance was under Theorem 1's `2 v / omega_max`.
    EnterDanger { distance: f64, close: bool },
    /// `danger -> safe` beyond `R_c_out`.
    ExitDanger { distance: f64 },
    /// A neighbour in danger went stale or out of `R_d`: its pair dropped to safe.
    Forgotten,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairEvent {
    pub other: Other,
    pub kind: PairEventKind,
}

/// A policy's output for one tick.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    pub command: Command,
    /// `danger` while any pair is in danger.
    pub mode: Mode,
    pub events: Vec<PairEvent>,
}
