//! `--live ADDR`: Foxglove's WebSocket server on the Foxglove log's own
//! channels, on loopback only.

use anyhow::{Context as _, Result};
use foxglove::{Context, WebSocketServerHandle};
use std::sync::Arc;

/// The live view's default address: Foxglove's, on loopback.
pub const DEFAULT_LIVE: &str = "127.0.0.1:8765";

/// `--live ADDR`, checked: loopback only (whoever reaches the port sees the
/// whole run; across hosts, forward it: `ssh -L 8765:127.0.0.1:8765 HOST`).
pub fn live_address(text: &str) -> Result<std::net::SocketAddr, String> {
    let addr: std::net::SocketAddr =
        text.parse().map_err(|_| format!("{text}: expected HOST:PORT with an IP address, e.g. {DEFAULT_LIVE}"))?;
    if !addr.ip().is_loopback() {
        return Err(format!(
            "{text}: the live view serves the whole run to whoever reaches it, so it listens on loopback only; to watch from another host, forward the port: ssh -L 8765:127.0.0.1:8765 THIS_HOST"
        ));
    }
    Ok(addr)
}

/// Foxglove's WebSocket server on `addr`, serving the channels of `ctx`. A
/// client that reads slowly or not at all costs the run nothing: the server
/// keeps a bounded queue per client and drops its oldest messages when full.
pub fn serve(ctx: &Arc<Context>, addr: std::net::SocketAddr, run: &str) -> Result<WebSocketServerHandle> {
    let server = ctx
        .websocket_server()
        .name(format!("uavca {run}"))
        .bind(addr.ip().to_string(), addr.port())
        .message_backlog_size(LIVE_BACKLOG)
        .start_blocking()
        .with_context(|| format!("--live {addr}: starting Foxglove's WebSocket server"))?;
    eprintln!("live view: open Foxglove, connect to ws://{addr}, load docs/foxglove-layout.json");
    Ok(server)
}

/// Messages queued per live client before its oldest are dropped.
pub const LIVE_BACKLOG: usize = 4096;
