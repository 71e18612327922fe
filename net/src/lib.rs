//! The Zenoh plumbing world and agents share: session configs, opening with a
//! deadline, publishers with the tick QoS, subscribers that hand samples to a
//! channel without ever blocking Zenoh's threads or that answer them in place,
//! and the agent's zenoh thread layout.

use std::time::Duration;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::sample::{Locality, SampleKind};
use zenoh::{Config, Session, Wait};

/// Something that arrived from Zenoh, handed to a loop through a channel.
#[derive(Debug)]
pub enum Inbound {
    /// A data sample: its key and raw payload (decoded by the loop, so a bad
    /// payload is counted there, never a panic in a callback).
    Data { key: String, payload: Vec<u8> },
    /// A liveliness token appeared.
    Joined { key: String },
    /// A liveliness token went away (undeclared, session closed, or process died).
    Left { key: String },
    /// A query to answer (the manifest): answered by the loop, not the callback.
    Query(zenoh::query::Query),
    /// The user interrupted (Ctrl-C / SIGTERM).
    Interrupted,
    /// A callback that answers its samples itself ([`answer`]) asks the loop
    /// to look at what they share (an error, the end of the run).
    Wake,
}

/// What went wrong talking to Zenoh; every variant names the key or endpoint.
#[derive(Debug, thiserror::Error)]
pub enum NetError {
    #[error("zenoh config {key} = {value}: {reason}")]
    Config { key: String, value: String, reason: String },
    #[error("opening a zenoh session to {what}: {reason}")]
    Open { what: String, reason: String },
    #[error("no zenoh router answered at {what} within {seconds:.0} s")]
    OpenTimeout { what: String, seconds: f64 },
    #[error("starting the zenoh open thread: {0}")]
    Thread(#[from] std::io::Error),
    #[error("declaring {what} {key}: {reason}")]
    Declare { what: &'static str, key: String, reason: String },
    #[error("publishing on {key}: {reason}")]
    Publish { key: String, reason: String },
    #[error("installing the Ctrl-C handler: {0}")]
    Interrupt(String),
    #[error("reading the zenoh config {path}: {reason}")]
    ConfigFile { path: String, reason: String },
    #[error("{path} is missing (write a set with `uavca-world certs --out DIR --ids ...`)")]
    MissingTlsFile { path: String },
}

pub type Result<T> = std::result::Result<T, NetError>;

mod agent_args;
mod config;
mod inflow;
mod logging;
mod parent;
pub use agent_args::AgentArgs;
pub use config::{
    client_config, is_loopback, listen_endpoints, router_config, SessionOptions, TlsFiles, Who, DEFAULT_LEASE,
};
pub use inflow::{inflow, Inflow, Outflow, Refused, MAX_PAYLOAD, QUEUE_BYTES};
pub use logging::{init_logging, DEFAULT_LOG_FILTER};
pub use parent::die_with;

/// Zenoh's thread layout for an agent (its `ZENOH_RUNTIME`): every zenoh
/// runtime handed over to one pool of two threads. By default zenoh reads a
/// socket on one thread (`app`), runs the receiving task on another (`rx`) and
/// writes on a third (`tx`): three thread wakes per message, which on a
/// machine with fewer cores than processes cost more than the message. With
/// one pool, the thread that reads a tick also answers it and usually writes
/// the answer. Two threads, not one: an answer published in a callback may
/// wait for a full queue, and the writer must be able to run meanwhile.
pub const AGENT_RUNTIME: &str =
    "(app: (worker_threads: 2), rx: (handover: app), tx: (handover: app), acc: (handover: app), net: (handover: app))";

/// Sets [`AGENT_RUNTIME`] as this process's zenoh thread layout, unless the
/// user set `ZENOH_RUNTIME` themselves. Call it first in `main`, before any
/// thread exists and before zenoh is used (zenoh reads it once, at its first use).
pub fn use_agent_runtime() {
    if std::env::var_os(ZENOH_RUNTIME).is_none() {
        std::env::set_var(ZENOH_RUNTIME, AGENT_RUNTIME);
    }
}

/// The variable zenoh reads its thread layout from (RON, see [`AGENT_RUNTIME`]).
pub const ZENOH_RUNTIME: &str = "ZENOH_RUNTIME";

/// Opens a session, giving up after `wait` with a message naming `what`.
/// (`open` blocks while a client retries its router, so it runs on its own thread.)
pub fn open_within(config: Config, wait: Duration, what: &str) -> Result<Session> {
    let (tx, rx) = flume::bounded(1);
    std::thread::Builder::new().name("zenoh-open".into()).spawn(move || {
        let _ = tx.send(zenoh::open(config).wait());
    })?;
    match rx.recv_timeout(wait) {
        Ok(Ok(s)) => Ok(s),
        Ok(Err(e)) => Err(NetError::Open { what: what.into(), reason: e.to_string() }),
        Err(_) => Err(NetError::OpenTimeout { what: what.into(), seconds: wait.as_secs_f64() }),
    }
}

/// A publisher for tick messages: real-time priority, express; `Block` is
/// lossless (lockstep), `Drop` suits realtime broadcasts.
pub fn tick_publisher(session: &Session, key: String, lossless: bool) -> Result<zenoh::pubsub::Publisher<'static>> {
    session
        .declare_publisher(key.clone())
        .priority(Priority::RealTime)
        .express(true)
        .congestion_control(if lossless { CongestionControl::Block } else { CongestionControl::Drop })
        .wait()
        .map_err(|e| NetError::Declare { what: "publisher", key, reason: e.to_string() })
}

/// Publishes one payload on a declared publisher.
pub fn publish(publisher: &zenoh::pubsub::Publisher<'static>, payload: Vec<u8>) -> Result<()> {
    publisher
        .put(payload)
        .wait()
        .map_err(|e| NetError::Publish { key: publisher.key_expr().as_str().to_string(), reason: e.to_string() })
}

/// A one-off message with the tick QoS (lossless).
pub fn put(session: &Session, key: &str, payload: Vec<u8>) -> Result<()> {
    session
        .put(key, payload)
        .priority(Priority::RealTime)
        .express(true)
        .congestion_control(CongestionControl::Block)
        .wait()
        .map_err(|e| NetError::Publish { key: key.into(), reason: e.to_string() })
}

/// Subscribes `key` and forwards every sample into `tx`, within its byte
/// budget (an oversize payload is not even copied). It never blocks.
pub fn forward(session: &Session, key: &str, tx: &Inflow) -> Result<zenoh::pubsub::Subscriber<()>> {
    let tx = tx.clone();
    answer(session, key, move |key, payload| match payload {
        Some(p) => tx.data(p.len(), || Inbound::Data { key: key.to_string(), payload: p.to_vec() }),
        None => tx.oversize(),
    })
}

/// Subscribes `key` (samples from other sessions only: a process's own
/// broadcasts are not news to it) and hands every sample to
/// `on_sample(key, payload)` in Zenoh's own callback, without a channel: for
/// messages a process answers at once (an agent's ticks), one thread wake
/// fewer per message than [`forward`]. The payload is `None` when it is larger
/// than [`MAX_PAYLOAD`]: such a payload is not read, not even copied.
/// `on_sample` must be quick and must not wait on the loop.
pub fn answer(
    session: &Session,
    key: &str,
    on_sample: impl Fn(&str, Option<&[u8]>) + Send + Sync + 'static,
) -> Result<zenoh::pubsub::Subscriber<()>> {
    session
        .declare_subscriber(key.to_string())
        .allowed_origin(Locality::Remote)
        .callback(move |s| {
            let key = s.key_expr().as_str();
            match s.payload().len() {
                n if n > MAX_PAYLOAD => on_sample(key, None),
                _ => on_sample(key, Some(&s.payload().to_bytes())),
            }
        })
        .wait()
        .map_err(|e| NetError::Declare { what: "subscriber", key: key.into(), reason: e.to_string() })
}

/// Watches liveliness tokens under `key` (those already alive included) and forwards joins and leaves.
pub fn forward_liveliness(session: &Session, key: &str, tx: &Inflow) -> Result<zenoh::pubsub::Subscriber<()>> {
    let tx = tx.clone();
    session
        .liveliness()
        .declare_subscriber(key.to_string())
        .history(true)
        .callback(move |s| {
            let key = s.key_expr().as_str().to_string();
            tx.control(match s.kind() {
                SampleKind::Put => Inbound::Joined { key },
                SampleKind::Delete => Inbound::Left { key },
            });
        })
        .wait()
        .map_err(|e| NetError::Declare { what: "liveliness subscriber", key: key.into(), reason: e.to_string() })
}

static INTERRUPT_TARGETS: std::sync::Mutex<Vec<Inflow>> = std::sync::Mutex::new(Vec::new());
static INTERRUPT_HANDLER: std::sync::OnceLock<std::result::Result<(), String>> = std::sync::OnceLock::new();
static EXIT_AFTER_INTERRUPT: std::sync::OnceLock<Duration> = std::sync::OnceLock::new();

/// After SIGINT/SIGTERM, let the loops this long to end on their own, then
/// end the process. For an agent: its world died (the parent-death signal) and
/// a publish may be waiting on a link that will never answer (set it once,
/// before [`interrupt_into`]; the world, which writes its run folder first, does not).
pub fn exit_after_interrupt(grace: Duration) {
    let _ = EXIT_AFTER_INTERRUPT.set(grace);
}

/// Routes SIGINT/SIGTERM into a loop's channel, so every wait ends on it.
/// The process-wide handler is installed once; each call adds a channel.
pub fn interrupt_into(tx: &Inflow) -> Result<()> {
    let mut targets = INTERRUPT_TARGETS.lock().map_err(|_| NetError::Interrupt("interrupt targets poisoned".into()))?;
    // A process that opens many sessions in turn (the bench) keeps only the live loops.
    targets.retain(|t| !t.is_closed());
    targets.push(tx.clone());
    drop(targets);
    INTERRUPT_HANDLER
        .get_or_init(|| {
            ctrlc::set_handler(|| {
                if let Ok(targets) = INTERRUPT_TARGETS.lock() {
                    for t in targets.iter() {
                        t.control(Inbound::Interrupted);
                    }
                }
                // This handler runs on ctrlc's own thread: waiting here holds up nothing else.
                if let Some(grace) = EXIT_AFTER_INTERRUPT.get() {
                    std::thread::sleep(*grace);
                    eprintln!("interrupted: leaving without waiting for the network");
                    std::process::exit(130);
                }
            })
            .map_err(|e| e.to_string())
        })
        .clone()
        .map_err(NetError::Interrupt)
}
