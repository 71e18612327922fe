//! The channel from Zenoh's callbacks to a process's loop, bounded in bytes:
//! a flood from the network can cost at most [`QUEUE_BYTES`] of queued
//! payloads, a payload beyond [`MAX_PAYLOAD`] is dropped unread, and every
//! drop is counted by reason for the loop to report. The callbacks never block.

use crate::Inbound;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;
use uavca_common::proto::drops::{DropCounts, DropReason};

/// The largest payload a loop accepts [bytes]: far above any message of a
/// run (a picture of 1000 neighbours is about 60 KiB), far below a flood's 1 MiB.
pub const MAX_PAYLOAD: usize = 256 << 10;
/// Payload bytes that may wait in the channel at once.
pub const QUEUE_BYTES: usize = 8 << 20;
/// What a queued query counts against [`QUEUE_BYTES`].
const QUERY_COST: usize = 1 << 10;

#[derive(Debug, Default)]
struct Gauge {
    queued: AtomicUsize,
    oversize: AtomicU64,
    overflow: AtomicU64,
}

/// Payloads the channel refused since the last look.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Refused {
    /// Larger than [`MAX_PAYLOAD`].
    pub oversize: u64,
    /// The channel held [`QUEUE_BYTES`] already.
    pub overflow: u64,
}

impl Refused {
    /// Adds these to a process's drop counts.
    pub fn count_into(self, drops: &mut DropCounts) {
        drops.add(DropReason::Oversize, self.oversize);
        drops.add(DropReason::QueueFull, self.overflow);
    }
}

/// The callbacks' end.
#[derive(Clone)]
pub struct Inflow {
    tx: flume::Sender<Inbound>,
    gauge: Arc<Gauge>,
}

/// The loop's end.
pub struct Outflow {
    rx: flume::Receiver<Inbound>,
    gauge: Arc<Gauge>,
}

/// A new bounded channel.
pub fn inflow() -> (Inflow, Outflow) {
    let (tx, rx) = flume::unbounded();
    let gauge = Arc::new(Gauge::default());
    (Inflow { tx, gauge: gauge.clone() }, Outflow { rx, gauge })
}

fn cost(inbound: &Inbound) -> usize {
    match inbound {
        Inbound::Data { payload, .. } => payload.len(),
        Inbound::Query(_) => QUERY_COST,
        Inbound::Joined { .. } | Inbound::Left { .. } | Inbound::Interrupted | Inbound::Wake => 0,
    }
}

impl Inflow {
    /// Hands a payload of `len` bytes over if it fits; `make` copies it only then.
    pub fn data(&self, len: usize, make: impl FnOnce() -> Inbound) {
        if len > MAX_PAYLOAD {
            return self.oversize();
        }
        self.bounded(len, make);
    }

    /// Counts a payload refused unread for its size (over [`MAX_PAYLOAD`]).
    pub fn oversize(&self) {
        self.gauge.oversize.fetch_add(1, Ordering::Relaxed);
    }

    /// A query, bounded like data.
    pub fn query(&self, query: zenoh::query::Query) {
        self.bounded(QUERY_COST, || Inbound::Query(query));
    }

    fn bounded(&self, len: usize, make: impl FnOnce() -> Inbound) {
        if self.gauge.queued.fetch_add(len, Ordering::AcqRel) + len > QUEUE_BYTES {
            self.gauge.queued.fetch_sub(len, Ordering::AcqRel);
            self.gauge.overflow.fetch_add(1, Ordering::Relaxed);
            return;
        }
        if self.tx.send(make()).is_err() {
            self.gauge.queued.fetch_sub(len, Ordering::AcqRel);
        }
    }

    /// Has the loop's end gone (nobody will read what is sent)?
    pub fn is_closed(&self) -> bool {
        self.tx.is_disconnected()
    }

    /// Presence and interrupts are never refused: they cost nothing to hold,
    /// and a loop must not miss one.
    pub fn control(&self, inbound: Inbound) {
        let _ = self.tx.send(inbound);
    }
}

impl Outflow {
    /// The next item before `deadline`, or `None` when it passes.
    pub fn recv_deadline(&self, deadline: Instant) -> Option<Inbound> {
        let got = self.rx.recv_deadline(deadline).ok()?;
        self.gauge.queued.fetch_sub(cost(&got), Ordering::AcqRel);
        Some(got)
    }

    /// The next item within `wait`, or `None`.
    pub fn recv_timeout(&self, wait: std::time::Duration) -> Option<Inbound> {
        self.recv_deadline(Instant::now() + wait)
    }

    /// What was refused since the last call.
    pub fn take_refused(&self) -> Refused {
        Refused {
            oversize: self.gauge.oversize.swap(0, Ordering::Relaxed),
            overflow: self.gauge.overflow.swap(0, Ordering::Relaxed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn data(n: usize) -> Inbound {
        Inbound::Data { key: "k".into(), payload: vec![0; n] }
    }

    #[test]
    fn a_flood_is_held_to_the_byte_budget_and_counted() {
        let (tx, rx) = inflow();
        let n = 64 << 10;
        for _ in 0..(QUEUE_BYTES / n + 10) {
            tx.data(n, || data(n));
        }
        tx.data(MAX_PAYLOAD + 1, || unreachable!("an oversize payload is never copied"));
        tx.control(Inbound::Interrupted);
        assert_eq!(rx.take_refused(), Refused { oversize: 1, overflow: 10 });
        let soon = || Instant::now() + Duration::from_millis(10);
        let mut got = 0;
        while let Some(i) = rx.recv_deadline(soon()) {
            got += matches!(i, Inbound::Data { .. }) as usize;
        }
        assert_eq!(got, QUEUE_BYTES / n, "everything within the budget arrives");
        // Drained, the budget is whole again.
        tx.data(n, || data(n));
        assert!(rx.recv_deadline(soon()).is_some());
        assert_eq!(rx.take_refused(), Refused::default());
    }
}
