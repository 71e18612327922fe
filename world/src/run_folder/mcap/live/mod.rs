//! `--live ADDR`: the log's channels served to Foxglove over its WebSocket
//! protocol while the run flies, on loopback only, from a thread of its own;
//! what every viewer was sent and missed is counted.

mod address;
mod connection;
pub mod hub;

pub use address::{live_address, DEFAULT_LIVE};
use anyhow::{Context as _, Result};
use foxglove::websocket::ws_protocol::server::ServerInfo;
use foxglove::Context;
use hub::{Hub, LiveViewStats};
use std::net::SocketAddr;
use std::sync::Arc;
use std::thread::JoinHandle;
use tokio::sync::oneshot;
use tokio_tungstenite::tungstenite::Message;

/// Data messages queued per viewer before its oldest are dropped. A viewer
/// that keeps up holds a handful; one that stopped reading holds this many
/// (about 1 MB for a small fleet's plot messages) and drops the rest.
pub const LIVE_BACKLOG: usize = 4096;

/// A running live view: its server thread and the hub it feeds from.
pub struct LiveView {
    hub: Arc<Hub>,
    ctx: Arc<Context>,
    stop: Option<oneshot::Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl LiveView {
    /// Binds `addr` and serves the channels of `ctx` (those declared so far
    /// and later ones) to every viewer that connects.
    pub fn start(ctx: &Arc<Context>, addr: SocketAddr, run: &str) -> Result<Self> {
        let listener = std::net::TcpListener::bind(addr).with_context(|| format!("--live {addr}: binding"))?;
        listener.set_nonblocking(true).with_context(|| format!("--live {addr}: setting up the listener"))?;
        let session = format!("{run}-{}", std::process::id());
        let info = Message::from(&ServerInfo::new(format!("uavca {run}")).with_session_id(session));
        let hub = Arc::new(Hub::new(LIVE_BACKLOG, info));
        ctx.add_sink(hub.clone());
        let (stop, stopped) = oneshot::channel();
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .context("--live: starting the live view's runtime")?;
        let serving = hub.clone();
        let thread = std::thread::Builder::new()
            .name("live-view".into())
            .spawn(move || runtime.block_on(accept(listener, serving, stopped)))
            .context("--live: starting the live view's thread")?;
        eprintln!("live view: open Foxglove, connect to ws://{addr}, load docs/foxglove-layout.json");
        Ok(LiveView { hub, ctx: ctx.clone(), stop: Some(stop), thread: Some(thread) })
    }

    /// Stops serving: every viewer is cut off at once (waiting for a graceful
    /// close would let a viewer that stopped reading hold the world's exit).
    pub fn stop(mut self) -> LiveViewStats {
        self.halt();
        self.hub.stats()
    }

    fn halt(&mut self) {
        self.ctx.remove_sink(self.hub_id());
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(thread) = self.thread.take() {
            // The runtime is dropped with the thread's closure: every
            // connection's task with it, wherever it waits.
            if thread.join().is_err() {
                tracing::warn!("the live view's thread panicked");
            }
        }
    }

    fn hub_id(&self) -> foxglove::SinkId {
        foxglove::Sink::id(self.hub.as_ref())
    }
}

impl Drop for LiveView {
    fn drop(&mut self) {
        self.halt();
    }
}

/// Accepts viewers until `stopped`.
async fn accept(listener: std::net::TcpListener, hub: Arc<Hub>, mut stopped: oneshot::Receiver<()>) {
    let listener = match tokio::net::TcpListener::from_std(listener) {
        Ok(l) => l,
        Err(e) => return tracing::warn!("live view: the listener: {e}"),
    };
    loop {
        tokio::select! {
            _ = &mut stopped => return,
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => drop(tokio::spawn(connection::serve_viewer(stream, hub.clone()))),
                Err(e) => {
                    // Out of descriptors, say: try again shortly rather than spin.
                    tracing::info!("live view: accept: {e}");
                    tokio::time::sleep(std::time::Duration::from_millis(50)).await;
                }
            },
        }
    }
}
