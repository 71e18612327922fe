//! One viewer's WebSocket connection: the handshake (Foxglove's
//! subprotocol), then its subscriptions in and its queues out.

use crate::run_folder::mcap::live::hub::{Hub, Viewer};
use foxglove::websocket::ws_protocol::client::ClientMessage;
use futures_util::{SinkExt, StreamExt};
use std::sync::Arc;
use std::time::Duration;
use tokio::net::TcpStream;
use tokio_tungstenite::tungstenite::handshake::server::{ErrorResponse, Request, Response};
use tokio_tungstenite::tungstenite::http::{HeaderValue, StatusCode};
use tokio_tungstenite::tungstenite::Message;

/// The subprotocols served, in order of preference: the Foxglove SDK's v1
/// and its earlier name; both carry channel schemas inline.
pub const SUBPROTOCOLS: [&str; 2] = ["foxglove.sdk.v1", "foxglove.websocket.v1"];

/// How long a connection may take to finish its WebSocket handshake.
const HANDSHAKE_WITHIN: Duration = Duration::from_secs(5);

/// The subprotocol to answer a client that offers `offered` (the values of
/// its `Sec-WebSocket-Protocol` headers), if it offers one we serve.
pub fn choose_subprotocol<'a>(offered: impl IntoIterator<Item = &'a str>) -> Option<&'static str> {
    let offered: Vec<&str> = offered.into_iter().flat_map(|h| h.split(',')).map(str::trim).collect();
    SUBPROTOCOLS.into_iter().find(|p| offered.contains(p))
}

/// Serves one viewer until it leaves, is cut off, or the server stops
/// (which drops this task wherever it waits).
pub async fn serve_viewer(stream: TcpStream, hub: Arc<Hub>) {
    let peer = stream.peer_addr().map(|a| a.to_string()).unwrap_or_else(|_| "?".into());
    let handshake = tokio_tungstenite::accept_hdr_async(stream, answer_handshake);
    let ws = match tokio::time::timeout(HANDSHAKE_WITHIN, handshake).await {
        Ok(Ok(ws)) => ws,
        Ok(Err(e)) => return tracing::info!("live view: {peer}: handshake refused: {e}"),
        Err(_) => return tracing::info!("live view: {peer}: no handshake within {HANDSHAKE_WITHIN:?}"),
    };
    tracing::info!("live view: viewer {peer} connected");
    let viewer = hub.join();
    let (mut out, mut incoming) = ws.split();
    let (control, data) = viewer.queues();
    while !viewer.is_cut_off() {
        let next = tokio::select! {
            biased;
            m = incoming.next() => match m {
                Some(Ok(m)) => { handle(&viewer, &m); continue }
                _ => break,
            },
            m = control.recv_async() => m,
            m = data.recv_async() => m.inspect(|m| viewer.took(m)),
        };
        let Ok(message) = next else { break };
        if out.send(message).await.is_err() {
            break;
        }
    }
    hub.leave(&viewer);
    tracing::info!("live view: viewer {peer} left");
}

/// Accepts the upgrade if the client offers a subprotocol we serve, naming it.
#[allow(clippy::result_large_err)] // tungstenite's callback type
fn answer_handshake(req: &Request, mut res: Response) -> Result<Response, ErrorResponse> {
    let offered = req.headers().get_all("sec-websocket-protocol").iter().filter_map(|h| h.to_str().ok());
    let Some(chosen) = choose_subprotocol(offered) else {
        let body = format!("expected Sec-WebSocket-Protocol {}", SUBPROTOCOLS.join(" or "));
        let mut refusal = ErrorResponse::new(Some(body));
        *refusal.status_mut() = StatusCode::BAD_REQUEST;
        return Err(refusal);
    };
    res.headers_mut().insert("sec-websocket-protocol", HeaderValue::from_static(chosen));
    Ok(res)
}

/// A viewer's message: subscriptions are kept, anything else is ignored
/// (this server offers no capabilities); a malformed one is logged and dropped.
fn handle(viewer: &Viewer, message: &Message) {
    if !matches!(message, Message::Text(_) | Message::Binary(_)) {
        return;
    }
    match ClientMessage::try_from(message) {
        Ok(ClientMessage::Subscribe(s)) => {
            s.subscriptions.iter().for_each(|s| viewer.subscribe(s.id, s.channel_id.into()))
        }
        Ok(ClientMessage::Unsubscribe(u)) => viewer.unsubscribe(&u.subscription_ids),
        Ok(_) => {}
        Err(e) => tracing::info!("live view: a viewer's message dropped: {e}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_subprotocol_is_one_we_serve_matched_whole() {
        assert_eq!(choose_subprotocol(["foxglove.sdk.v1"]), Some("foxglove.sdk.v1"));
        assert_eq!(choose_subprotocol(["foxglove.websocket.v1"]), Some("foxglove.websocket.v1"));
        assert_eq!(choose_subprotocol(["foxglove.websocket.v1, foxglove.sdk.v1"]), Some("foxglove.sdk.v1"));
        assert_eq!(choose_subprotocol(["foxglove.sdk.v1.1", " foxglove.sdk.v1"]), Some("foxglove.sdk.v1"));
        // v1.1 (schema tables) is not served, and a prefix is not a match.
        assert_eq!(choose_subprotocol(["foxglove.sdk.v1.1"]), None);
        assert_eq!(choose_subprotocol(["foxglove.sdk"]), None);
        assert_eq!(choose_subprotocol([]), None);
    }
}
