//! `uavca-world router`: a plain Zenoh router, for when no `zenohd` is at hand
//! (and for testing `--connect` against a router the world does not own).

use anyhow::Result;
use std::time::Duration;
use uavca_net as net;

/// Routes until interrupted, or for `seconds` if given, with `options`
/// (TLS, access control, a base config).
pub fn serve_router(listen: &str, seconds: Option<f64>, options: &net::SessionOptions) -> Result<()> {
    let limit = match seconds {
        Some(s) => crate::seconds("for", s)?,
        None => Duration::from_secs(u32::MAX as u64),
    };
    let session = net::open_within(
        net::router_config(listen, options)?,
        Duration::from_secs(30),
        &format!("listen on {listen}"),
    )?;
    eprintln!("zenoh router listening on {listen} (Ctrl-C to stop)");
    let (tx, rx) = net::inflow();
    net::interrupt_into(&tx)?;
    let _ = rx.recv_timeout(limit);
    drop(session);
    Ok(())
}
