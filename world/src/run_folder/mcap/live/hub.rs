//! The live view's hub: a sink of the log's Foxglove context that hands each
//! message to every viewer subscribed to its channel, through a bounded
//! queue per viewer that drops its oldest message when full — and counts it.
//!
//! Why our own and not the SDK's server: the SDK's WebSocket server drops a
//! slow viewer's messages the same way but reports no count (its
//! `SentLossy` result is dead code in foxglove 0.30.3), and a run must say
//! what its viewers missed. The protocol's messages are still the SDK's own
//! (`foxglove::websocket::ws_protocol`), so the wire is what Foxglove reads.
//! The SDK exports its `Sink` trait but marks it `#[doc(hidden)]`: an upgrade
//! of the SDK (Cargo.lock holds 0.30.3) must check it again.

use foxglove::websocket::ws_protocol::server::{advertise::advertise_channels, MessageData, Status};
use foxglove::{ChannelId, FoxgloveError, Metadata, RawChannel, Sink, SinkId};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use tokio_tungstenite::tungstenite::Message;

/// What the live view did over a run: written to `summary.json` as `live_view`.
pub use uavca_common::score::summary::LiveViewStats;

/// One connected viewer: what it subscribed to and its two queues.
pub struct Viewer {
    /// Channel → the viewer's subscription id for it.
    subscriptions: Mutex<HashMap<ChannelId, u32>>,
    /// Messages of subscribed channels, oldest dropped when full, or when
    /// they would hold more than `byte_budget` bytes (`bytes` now).
    data: (flume::Sender<Message>, flume::Receiver<Message>),
    bytes: AtomicUsize,
    byte_budget: usize,
    /// The protocol's own messages (server info, advertisements, status):
    /// never dropped; a viewer that lets them fill is cut off instead.
    control: (flume::Sender<Message>, flume::Receiver<Message>),
    /// Set when the viewer must be disconnected (its control queue overflowed).
    cut_off: AtomicBool,
    /// Whether it was told that it is missing messages.
    warned: AtomicBool,
}

impl Viewer {
    fn new(backlog: Backlog) -> Self {
        Viewer {
            subscriptions: Mutex::new(HashMap::new()),
            data: flume::bounded(backlog.messages),
            bytes: AtomicUsize::new(0),
            byte_budget: backlog.bytes,
            control: flume::bounded(CONTROL_BACKLOG),
            cut_off: AtomicBool::new(false),
            warned: AtomicBool::new(false),
        }
    }

    /// Subscribes `id` to `channel` (a second subscription to it replaces the first).
    pub fn subscribe(&self, id: u32, channel: ChannelId) {
        lock(&self.subscriptions).insert(channel, id);
    }

    /// Ends the subscriptions `ids`.
    pub fn unsubscribe(&self, ids: &[u32]) {
        lock(&self.subscriptions).retain(|_, sub| !ids.contains(sub));
    }

    fn subscription(&self, channel: ChannelId) -> Option<u32> {
        lock(&self.subscriptions).get(&channel).copied()
    }

    /// The queues the viewer's connection sends from: control, then data
    /// (tell [`Viewer::took`] of each data message taken).
    pub fn queues(&self) -> (&flume::Receiver<Message>, &flume::Receiver<Message>) {
        (&self.control.1, &self.data.1)
    }

    /// A data message left the queue.
    pub fn took(&self, message: &Message) {
        self.bytes.fetch_sub(message.len(), Ordering::Relaxed);
    }

    /// Takes the oldest data message out of the queue, if any.
    fn drop_oldest(&self) -> bool {
        self.data.1.try_recv().map(|old| self.took(&old)).is_ok()
    }

    /// Whether the connection must close.
    pub fn is_cut_off(&self) -> bool {
        self.cut_off.load(Ordering::Relaxed)
    }

    /// Queues a protocol message; a viewer whose control queue is full is cut off.
    fn send_control(&self, message: Message) {
        if self.control.0.try_send(message).is_err() {
            self.cut_off.store(true, Ordering::Relaxed);
        }
    }

    /// Queues a data message, dropping the oldest ones while the queue is
    /// full or over its byte budget (a message larger than the whole budget
    /// still goes, alone); how many were dropped.
    fn send_lossy(&self, mut message: Message) -> u64 {
        let len = message.len();
        let mut dropped = 0;
        while self.bytes.load(Ordering::Relaxed) + len > self.byte_budget && self.drop_oldest() {
            dropped += 1;
        }
        // Counted before it is visible, so that its taking never comes first.
        self.bytes.fetch_add(len, Ordering::Relaxed);
        loop {
            match self.data.0.try_send(message) {
                Ok(()) => return dropped,
                Err(flume::TrySendError::Full(back)) => {
                    message = back;
                    dropped += u64::from(self.drop_oldest());
                }
                // Unreachable while the viewer holds its own receiver; nothing is queued then.
                Err(flume::TrySendError::Disconnected(_)) => {
                    self.bytes.fetch_sub(len, Ordering::Relaxed);
                    return dropped + 1;
                }
            }
        }
    }
}

/// Protocol messages queued per viewer before it is cut off.
const CONTROL_BACKLOG: usize = 64;

/// How much one viewer's data queue holds at most: messages, and bytes.
#[derive(Debug, Clone, Copy)]
pub struct Backlog {
    pub messages: usize,
    pub bytes: usize,
}

/// The sink: every channel of the log, every viewer, and the counts.
pub struct Hub {
    id: SinkId,
    backlog: Backlog,
    channels: Mutex<Vec<Arc<RawChannel>>>,
    viewers: Mutex<Vec<Arc<Viewer>>>,
    server_info: Message,
    viewers_seen: AtomicU64,
    queued: AtomicU64,
    dropped: AtomicU64,
}

impl Hub {
    /// A hub whose viewers each queue up to `backlog` of data, greeting
    /// each with `server_info`.
    pub fn new(backlog: Backlog, server_info: Message) -> Self {
        Hub {
            id: SinkId::next(),
            backlog,
            channels: Mutex::new(Vec::new()),
            viewers: Mutex::new(Vec::new()),
            server_info,
            viewers_seen: AtomicU64::new(0),
            queued: AtomicU64::new(0),
            dropped: AtomicU64::new(0),
        }
    }

    /// A new viewer, greeted with the server info and every channel so far.
    pub fn join(&self) -> Arc<Viewer> {
        let viewer = Arc::new(Viewer::new(self.backlog));
        viewer.send_control(self.server_info.clone());
        // Under the channels' lock, so that a channel added meanwhile is
        // advertised exactly once: here or by `add_channels`.
        let channels = lock(&self.channels);
        let advertise = advertise_channels(channels.iter());
        if !advertise.channels.is_empty() {
            viewer.send_control(Message::from(&advertise));
        }
        lock(&self.viewers).push(viewer.clone());
        drop(channels);
        self.viewers_seen.fetch_add(1, Ordering::Relaxed);
        viewer
    }

    /// Forgets a viewer whose connection ended.
    pub fn leave(&self, viewer: &Arc<Viewer>) {
        lock(&self.viewers).retain(|v| !Arc::ptr_eq(v, viewer));
    }

    /// The counts so far.
    pub fn stats(&self) -> LiveViewStats {
        LiveViewStats {
            viewers: self.viewers_seen.load(Ordering::Relaxed),
            queued: self.queued.load(Ordering::Relaxed),
            dropped: self.dropped.load(Ordering::Relaxed),
        }
    }

    /// Tells a viewer, once, that it reads too slowly to get everything.
    fn warn(viewer: &Viewer) {
        if !viewer.warned.swap(true, Ordering::Relaxed) {
            let status = Status::warning("uavca: this viewer reads more slowly than the run flies; its oldest messages are being dropped (counted in summary.json, live_view.dropped)");
            viewer.send_control(Message::from(&status));
        }
    }
}

impl Sink for Hub {
    fn id(&self) -> SinkId {
        self.id
    }

    fn log(&self, channel: &RawChannel, msg: &[u8], metadata: &Metadata) -> Result<(), FoxgloveError> {
        for viewer in lock(&self.viewers).iter() {
            let Some(sub) = viewer.subscription(channel.id()) else { continue };
            let message = Message::from(&MessageData::new(sub, metadata.log_time, msg));
            self.queued.fetch_add(1, Ordering::Relaxed);
            let dropped = viewer.send_lossy(message);
            if dropped > 0 {
                self.dropped.fetch_add(dropped, Ordering::Relaxed);
                Hub::warn(viewer);
            }
        }
        Ok(())
    }

    fn add_channels(&self, added: &[&Arc<RawChannel>]) -> Option<Vec<ChannelId>> {
        let mut channels = lock(&self.channels);
        channels.extend(added.iter().map(|c| Arc::clone(c)));
        let advertise = advertise_channels(added.iter().copied());
        if !advertise.channels.is_empty() {
            let message = Message::from(&advertise);
            lock(&self.viewers).iter().for_each(|v| v.send_control(message.clone()));
        }
        // Every channel, subscribed or not: a viewer's choice is made here, per message.
        None
    }

    fn remove_channel(&self, channel: &RawChannel) {
        lock(&self.channels).retain(|c| c.id() != channel.id());
    }
}

/// A lock that a panicked holder did not poison for everyone else (the data
/// are plain maps and lists, whole after any single operation).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::Context;

    fn data_of(m: &Message) -> (u32, Vec<u8>) {
        let Message::Binary(b) = m else { panic!("not a data message: {m:?}") };
        assert_eq!(b[0], 1, "opcode of MessageData");
        (u32::from_le_bytes(b[1..5].try_into().unwrap()), b[13..].to_vec())
    }

    fn texts(rx: &flume::Receiver<Message>) -> Vec<String> {
        rx.try_iter().map(|m| m.into_text().unwrap().to_string()).collect()
    }

    /// A context with channels `/a` and `/b`, a hub of backlog 3 on it, and one
    /// viewer. Keep `ctx` bound: a dropped context logs to no sink.
    struct Setup {
        ctx: Arc<Context>,
        a: Arc<RawChannel>,
        b: Arc<RawChannel>,
        hub: Arc<Hub>,
        viewer: Arc<Viewer>,
    }

    fn setup() -> Setup {
        let ctx = Context::new();
        let raw = |t: &str| ctx.channel_builder(t).message_encoding("json").build_raw().unwrap();
        let (a, b) = (raw("/a"), raw("/b"));
        let backlog = Backlog { messages: 3, bytes: 1 << 20 };
        let hub = Arc::new(Hub::new(backlog, Message::text("{\"op\":\"serverInfo\"}")));
        ctx.add_sink(hub.clone());
        let viewer = hub.join();
        Setup { ctx, a, b, hub, viewer }
    }

    #[test]
    fn a_new_viewer_is_greeted_and_told_every_channel() {
        let Setup { ctx: _ctx, a, b, viewer, .. } = setup();
        let control = texts(viewer.queues().0);
        assert_eq!(control.len(), 2, "{control:?}");
        assert!(control[0].contains("serverInfo"));
        let advertise: serde_json::Value = serde_json::from_str(&control[1]).unwrap();
        assert_eq!(advertise["op"], "advertise");
        let mut ids: Vec<u64> =
            advertise["channels"].as_array().unwrap().iter().map(|c| c["id"].as_u64().unwrap()).collect();
        ids.sort_unstable();
        assert_eq!(ids, vec![u64::from(a.id()), u64::from(b.id())]);
    }

    #[test]
    fn only_subscribed_channels_are_queued_and_a_full_queue_drops_its_oldest_and_counts_them() {
        let Setup { ctx: _ctx, a, b, hub, viewer } = setup();
        viewer.subscribe(7, a.id());
        for k in 0..5u8 {
            a.log(&[k]);
            b.log(&[100 + k]);
        }
        let queued: Vec<(u32, Vec<u8>)> = viewer.queues().1.try_iter().map(|m| data_of(&m)).collect();
        assert_eq!(queued, vec![(7, vec![2]), (7, vec![3]), (7, vec![4])], "the newest three of /a, none of /b");
        assert_eq!(hub.stats(), LiveViewStats { viewers: 1, queued: 5, dropped: 2 });
        // Told once, after the greeting, that it is missing messages.
        let control = texts(viewer.queues().0);
        assert_eq!(control.len(), 3, "{control:?}");
        assert!(control[2].contains("\"op\":\"status\"") && control[2].contains("dropped"), "{}", control[2]);
    }

    #[test]
    fn an_unsubscribed_or_departed_viewer_gets_nothing_more() {
        let Setup { ctx: _ctx, a, hub, viewer, .. } = setup();
        viewer.subscribe(7, a.id());
        a.log(b"1");
        viewer.unsubscribe(&[7]);
        a.log(b"2");
        viewer.subscribe(8, a.id());
        hub.leave(&viewer);
        a.log(b"3");
        assert_eq!(viewer.queues().1.len(), 1);
        assert_eq!(hub.stats(), LiveViewStats { viewers: 1, queued: 1, dropped: 0 });
    }

    #[test]
    fn a_channel_declared_later_is_advertised_to_viewers_already_there() {
        let Setup { ctx, viewer, .. } = setup();
        let _ = texts(viewer.queues().0);
        let c = ctx.channel_builder("/c").message_encoding("json").build_raw().unwrap();
        let control = texts(viewer.queues().0);
        assert_eq!(control.len(), 1, "{control:?}");
        assert!(control[0].contains("\"/c\"") && control[0].contains(&format!("\"id\":{}", u64::from(c.id()))));
    }

    #[test]
    fn a_viewer_whose_control_queue_overflows_is_cut_off() {
        let Setup { ctx, viewer, .. } = setup();
        assert!(!viewer.is_cut_off());
        let _more: Vec<_> = (0..CONTROL_BACKLOG)
            .map(|k| ctx.channel_builder(format!("/more{k}")).message_encoding("json").build_raw().unwrap())
            .collect();
        assert!(viewer.is_cut_off());
    }

    #[test]
    fn a_queue_over_its_byte_budget_drops_its_oldest_too_and_takes_its_bytes_back() {
        let viewer = Viewer::new(Backlog { messages: 100, bytes: 250 });
        let data = |n: usize| Message::binary(vec![0u8; n]);
        assert_eq!(viewer.send_lossy(data(100)), 0);
        assert_eq!(viewer.send_lossy(data(100)), 0);
        // 300 > 250: the oldest goes.
        assert_eq!(viewer.send_lossy(data(100)), 1);
        assert_eq!(viewer.bytes.load(Ordering::Relaxed), 200);
        // Larger than the whole budget: it empties the queue and goes alone.
        assert_eq!(viewer.send_lossy(data(400)), 2);
        assert_eq!(viewer.queues().1.len(), 1);
        let m = viewer.queues().1.try_recv().unwrap();
        viewer.took(&m);
        assert_eq!(viewer.bytes.load(Ordering::Relaxed), 0);
    }
}
