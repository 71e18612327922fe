//! Why an agent stopped: every way its flight can end other than the world's `End`.

use uavca_common::engine::pilot::PilotError;
use uavca_common::model::scenario::ScenarioError;
use uavca_common::proto::keys::BadRunName;
use uavca_net::NetError;

#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    #[error(transparent)]
    Net(#[from] NetError),
    #[error(transparent)]
    RunName(#[from] BadRunName),
    #[error("no world found for {at} within {seconds:.0} s")]
    NoWorld { at: String, seconds: f64 },
    #[error("querying {key}: {source}")]
    Query { key: String, source: zenoh::Error },
    #[error("several runs at {at}: {}; choose one with --run", runs.join(", "))]
    SeveralRuns { at: String, runs: Vec<String> },
    #[error("the world's manifest is not a valid scenario: {0}")]
    Manifest(ScenarioError),
    #[error("joining run {run}: {source}")]
    Join { run: String, source: PilotError },
    #[error("--floor-echo needs --run")]
    FloorNeedsRun,
    #[error("declaring liveliness {key}: {source}")]
    Declare { key: String, source: zenoh::Error },
    #[error("the world of run {run} did not admit vehicle {id} within {seconds:.0} s")]
    NotAdmitted { run: String, id: u32, seconds: f64 },
    /// The world's own words, from its admission message.
    #[error("vehicle {id} refused by run {run}: {reason}")]
    Refused { run: String, id: u32, reason: String },
    #[error("no word from the world of run {run} for {seconds:.1} s, and it does not answer")]
    WorldSilent { run: String, seconds: f64 },
    #[error("the world of run {run} left before the end of the run")]
    WorldLeft { run: String },
    #[error("interrupted")]
    Interrupted,
}
