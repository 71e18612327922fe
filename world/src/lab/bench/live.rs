//! What the live view costs a run (`--live`): a lockstep `run` of agents on
//! a circle without the live view, with it and no viewer, and with a viewer
//! subscribed to every channel that never reads ([`stall`]), best of the
//! plan's repeats each; the stalled run's trajectory against the plain one's.

use crate::lab::bench::flights::{circle_of, fly_agents};
use crate::lab::bench::rows::{LiveRow, Plan};
use crate::run_folder::mcap::McapSpec;
use crate::runtime::net_world::free_loopback_endpoint;
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use uavca_common::score::summary::LiveViewStats;

/// Measures the live view's row of `plan`.
pub fn live(plan: &Plan, agent_bin: &Path, scratch: &Path) -> Result<LiveRow> {
    let n = plan.live_agents;
    let scenario = circle_of(n, plan.live_ticks, 0.01, &[])?;
    let (mut plain, mut live, mut stalled, mut same) = (0.0_f64, 0.0_f64, 0.0_f64, true);
    let mut missed = LiveViewStats::default();
    for k in 0..plan.repeats {
        let fly = |tag: &str, spec: McapSpec| {
            let dir = scratch.join(format!("live{k}{tag}"));
            let s =
                fly_agents(&scenario, agent_bin, &dir, &format!("l{k}{tag}"), &free_loopback_endpoint("tcp")?, spec)?
                    .summary;
            Ok::<_, anyhow::Error>((s.ticks as f64 / s.wall_seconds, dir, s.live_view.unwrap_or_default()))
        };
        let (rate, plain_dir, _) = fly("p", McapSpec::default())?;
        plain = plain.max(rate);
        live = live.max(fly("l", McapSpec { live: Some(free_address()?), ..Default::default() })?.0);
        let addr = free_address()?;
        let stop = AtomicBool::new(false);
        let (rate, dir, counts) = std::thread::scope(|s| {
            let viewer = s.spawn(|| stall(addr, &stop));
            let flown = fly("s", McapSpec { live: Some(addr), ..Default::default() });
            stop.store(true, Ordering::Relaxed);
            let subscribed = viewer.join().map_err(|_| anyhow::anyhow!("the stalled viewer panicked"))??;
            anyhow::ensure!(subscribed > 0, "the stalled viewer subscribed to nothing");
            flown
        })?;
        stalled = stalled.max(rate);
        missed.queued += counts.queued;
        missed.dropped += counts.dropped;
        let read = |d: &Path| std::fs::read(d.join("trajectory.csv")).context("reading a bench run's trajectory");
        same &= read(&dir)? == read(&plain_dir)?;
    }
    eprintln!("bench: live view at {n} agents: {plain:.0} ticks/s plain, {live:.0} with --live, {stalled:.0} with a stalled viewer");
    Ok(LiveRow {
        agents: n,
        ticks: plan.live_ticks,
        plain_rate: plain,
        live_rate: live,
        stalled_rate: stalled,
        same_trajectory: same,
        stalled_queued: missed.queued,
        stalled_dropped: missed.dropped,
    })
}

/// A free loopback address for the live view.
fn free_address() -> Result<SocketAddr> {
    let ep = free_loopback_endpoint("tcp")?;
    ep.trim_start_matches("tcp/").parse().with_context(|| format!("{ep}: not an address"))
}

/// A Foxglove viewer that connects to `addr` (waiting for the server, at most
/// a minute), subscribes to every channel advertised, and then never reads
/// again until `stop`. Returns how many channels it subscribed to.
pub fn stall(addr: SocketAddr, stop: &AtomicBool) -> Result<usize> {
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut ws = loop {
        match TcpStream::connect(addr) {
            Ok(s) => break s,
            Err(_) if Instant::now() < deadline && !stop.load(Ordering::Relaxed) => {
                std::thread::sleep(Duration::from_millis(5))
            }
            Err(e) => return Err(e).with_context(|| format!("connecting to the live view at {addr}")),
        }
    };
    ws.set_read_timeout(Some(Duration::from_secs(10)))?;
    write!(ws, "GET / HTTP/1.1\r\nHost: {addr}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n")?;
    let mut head = Vec::new();
    while !head.ends_with(b"\r\n\r\n") {
        let mut b = [0u8; 1];
        ws.read_exact(&mut b).context("reading the live view's handshake")?;
        head.push(b[0]);
    }
    let ids = loop {
        let text = read_text_frame(&mut ws)?;
        let msg: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
        if msg["op"] == "advertise" {
            break msg["channels"]
                .as_array()
                .map(|c| c.iter().filter_map(|c| c["id"].as_u64()).collect::<Vec<_>>())
                .unwrap_or_default();
        }
    };
    let subs: Vec<serde_json::Value> = ids.iter().map(|id| serde_json::json!({"id": id, "channelId": id})).collect();
    write_text_frame(&mut ws, &serde_json::json!({"op": "subscribe", "subscriptions": subs}).to_string())?;
    while !stop.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(ids.len())
}

/// The next text frame from the server (unmasked, unfragmented), skipping binary ones.
fn read_text_frame(ws: &mut TcpStream) -> Result<String> {
    loop {
        let mut h = [0u8; 2];
        ws.read_exact(&mut h).context("reading a frame from the live view")?;
        let len = match h[1] & 0x7f {
            126 => {
                let mut l = [0u8; 2];
                ws.read_exact(&mut l)?;
                u64::from(u16::from_be_bytes(l))
            }
            127 => {
                let mut l = [0u8; 8];
                ws.read_exact(&mut l)?;
                u64::from_be_bytes(l)
            }
            l => u64::from(l),
        };
        anyhow::ensure!(len < 64 << 20, "a live view frame of {len} bytes");
        let mut payload = vec![0u8; len as usize];
        ws.read_exact(&mut payload)?;
        if h[0] & 0x0f == 1 {
            return String::from_utf8(payload).context("a live view text frame");
        }
    }
}

/// Sends `text` as one masked client frame (RFC 6455 5.3; the mask need not be secret here).
fn write_text_frame(ws: &mut TcpStream, text: &str) -> Result<()> {
    let mask = [0x37u8, 0xfa, 0x21, 0x3d];
    let data = text.as_bytes();
    let mut frame = vec![0x81u8];
    match data.len() {
        n if n < 126 => frame.push(0x80 | n as u8),
        n if n <= 0xffff => {
            frame.push(0x80 | 126);
            frame.extend_from_slice(&(n as u16).to_be_bytes());
        }
        n => {
            frame.push(0x80 | 127);
            frame.extend_from_slice(&(n as u64).to_be_bytes());
        }
    }
    frame.extend_from_slice(&mask);
    frame.extend(data.iter().enumerate().map(|(i, b)| b ^ mask[i % 4]));
    ws.write_all(&frame).context("subscribing on the live view")
}

/// The section: its table and what it says.
pub fn live_part(md: &mut String, r: &LiveRow) -> Result<()> {
    writeln!(md, "\n### Live view\n")?;
    writeln!(
        md,
        "`run` of {} agents on a circle in lockstep, {} ticks, loopback TCP: without `--live`, with it and no viewer, and with a viewer that subscribes to every channel and then never reads (the bench's own WebSocket client). Best of each over the repeats; the stalled viewer's messages, summed over the repeats, from each run's `summary.json` (`live_view`).\n",
        r.agents, r.ticks
    )?;
    let mut t = crate::lab::markdown::Table::new([
        "agents",
        "ticks",
        "plain ticks/s",
        "--live ticks/s",
        "stalled viewer ticks/s",
        "--live costs per tick [µs]",
        "stalled / plain",
        "trajectory as without",
        "stalled viewer: dropped / queued",
    ])
    .right_aligned();
    t.row([
        r.agents.to_string(),
        r.ticks.to_string(),
        format!("{:.0}", r.plain_rate),
        format!("{:.0}", r.live_rate),
        format!("{:.0}", r.stalled_rate),
        format!("{:.0}", r.live_cost_us()),
        format!("{:.2}", r.stalled_ratio()),
        if r.same_trajectory { "byte-identical" } else { "DIFFERS" }.into(),
        format!("{} / {}", r.stalled_dropped, r.stalled_queued),
    ]);
    md.push_str(&t.render());
    Ok(())
}
