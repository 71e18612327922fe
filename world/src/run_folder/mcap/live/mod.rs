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
use hub::{Backlog, Hub, LiveViewStats};
use std::net::SocketAddr;
use std::sync::Arc;
use std::thread::JoinHandle;
use tokio::sync::{oneshot, Semaphore};
use tokio_tungstenite::tungstenite::Message;

/// Data queued per viewer before its oldest messages are dropped: 4096
/// messages, 64 MB. A viewer that keeps up holds a handful; one that stopped
/// reading holds this much and drops the rest (a small fleet's plot messages
/// are about 300 bytes, a scene of every path up to 1.5 MB).
pub const LIVE_BACKLOG: Backlog = Backlog { messages: 4096, bytes: 64 << 20 };

/// Viewers served at once, handshakes included; more are refused at once,
/// so that connections cannot make the run copy its messages without end.
pub const MAX_VIEWERS: usize = 16;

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
    let seats = Arc::new(Semaphore::new(MAX_VIEWERS));
    loop {
        tokio::select! {
            _ = &mut stopped => return,
            accepted = listener.accept() => match accepted {
                Ok((stream, peer)) => match seats.clone().try_acquire_owned() {
                    // The seat is held until the connection's task ends.
                    Ok(seat) => {
                        let hub = hub.clone();
                        drop(tokio::spawn(async move {
                            connection::serve_viewer(stream, hub).await;
                            drop(seat);
                        }))
                    }
                    Err(_) => tracing::warn!("live view: {peer} refused: {MAX_VIEWERS} viewers already"),
                },
                Err(e) => {
                    // Out of descriptors, say: try again shortly rather than spin.
                    tracing::info!("live view: accept: {e}");
                    tokio::time::sleep(std::time::Duration::from_millis(50)).await;
                }
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{ErrorKind, Read};
    use std::net::TcpStream;
    use std::time::Duration;

    /// Reads one byte within `within`: `Some(true)` when the server closed
    /// the connection, `Some(false)` when it still holds it open and silent.
    fn closed(s: &mut TcpStream, within: Duration) -> Option<bool> {
        s.set_read_timeout(Some(within)).unwrap();
        match s.read(&mut [0u8; 1]) {
            Ok(0) => Some(true),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => Some(false),
            Err(_) => Some(true),
            Ok(_) => None,
        }
    }

    #[test]
    fn connections_beyond_the_seats_are_refused_at_once() {
        let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let addr: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
        let ctx = Context::new();
        let live = LiveView::start(&ctx, addr, "seats").unwrap();
        let mut seated: Vec<TcpStream> = (0..MAX_VIEWERS).map(|_| TcpStream::connect(addr).unwrap()).collect();
        // Let the server seat them (each waits for its handshake, up to 5 s).
        std::thread::sleep(Duration::from_millis(300));
        let mut extra = TcpStream::connect(addr).unwrap();
        assert_eq!(closed(&mut extra, Duration::from_secs(2)), Some(true), "the extra connection was kept");
        assert_eq!(closed(&mut seated[0], Duration::from_millis(200)), Some(false), "a seated one was closed");
        assert_eq!(live.stop(), LiveViewStats::default(), "no viewer finished a handshake");
    }
}
