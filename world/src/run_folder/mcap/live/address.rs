//! `--live ADDR`: the address, checked (loopback only).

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
