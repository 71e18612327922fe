//! A hostile client floods every key of a lockstep run with junk (empty,
//! random, truncated, 1 MiB, wrong version, trailing bytes) and replays of
//! valid messages from earlier ticks, for the whole run. The world and every
//! agent stay under 64 MB resident, each counts what it dropped (the world in
//! its summary, every agent in its closing log line), and the flight equals
//! the clean reference byte for byte. Loopback, a free port, multicast
//! scouting off, every process reaped by its guard.

use std::process::Command;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use uavca_common::proto::keys::Keys;
use uavca_common::proto::wire::PROTOCOL_VERSION;
use uavca_net as net;
use uavca_tests::*;
use zenoh::qos::CongestionControl;
use zenoh::Wait;

const T: Duration = Duration::from_secs(120);
const RSS_LIMIT: u64 = 64 << 20;
const VEHICLES: u32 = 8;

/// A small xorshift: the junk is seeded, so a failure replays.
struct Junk(u64);

impl Junk {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.next() as u8).collect()
    }

    /// One hostile payload of kind `k`, built from a valid message `valid` where one is needed.
    fn payload(&mut self, k: u64, valid: &[u8]) -> Vec<u8> {
        match k % 7 {
            0 => Vec::new(),
            1 => {
                let n = (self.next() % 200) as usize;
                self.bytes(n)
            }
            2 => valid[..valid.len() / 2].to_vec(),
            3 => vec![0xAB; 1 << 20],
            4 => {
                let mut v = valid.to_vec();
                v[0] = PROTOCOL_VERSION.wrapping_add(1);
                v
            }
            5 => {
                let mut v = valid.to_vec();
                v.extend_from_slice(&[0, 1, 2, 3]);
                v
            }
            // A replay: a valid message of an earlier tick, sent again.
            _ => valid.to_vec(),
        }
    }
}

#[test]
fn a_flood_of_junk_and_replays_on_every_key_changes_nothing_and_costs_bounded_memory() {
    let dir = tmp("flood");
    let file = dir.join("circle.toml");
    let gen = ["gen", "circle", "-n", "8", "--radius", "80", "--duration", "30", "--out"];
    let o = output_within(Command::new(bin("uavca-world")).args(gen).arg(&file), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let sim = dir.join("sim");
    let o = output_within(Command::new(bin("uavca-world")).arg("sim").arg(&file).arg("--out").arg(&sim), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let ep = free_endpoint();
    let run = format!("flood{}", std::process::id());
    let out = dir.join("run");
    // Each agent's closing line says what it dropped, by reason (at info,
    // which `Proc` asks of the world and, by inheritance, of its agents).
    let mut world = Proc::start(
        Command::new(bin("uavca-world"))
            .arg("run")
            .arg(&file)
            .args(["--listen", &ep, "--run", &run, "--out"])
            .arg(&out),
    );
    let keys = Keys::new(&run).unwrap();
    let session =
        net::open_within(net::client_config(&ep, &Default::default()).unwrap(), T, &ep).expect("the flooder connects");
    // Valid messages to replay: whatever the flooder overhears of the run.
    let (tx, rx) = net::inflow();
    let _heard: Vec<_> = [keys.truth_all(), keys.picture_all(), keys.state_all(), keys.cmd_all()]
        .iter()
        .map(|k| net::forward(&session, k, &tx).unwrap())
        .collect();
    world.wait_line("roster complete", T);

    let mut targets: Vec<String> = vec![keys.control()];
    for id in 0..VEHICLES {
        targets.extend([keys.truth(id), keys.picture(id), keys.admission(id), keys.state(id), keys.cmd(id)]);
    }
    let stop = Arc::new(AtomicBool::new(false));
    // Payloads handed to zenoh: with congestion control `Drop` some never leave
    // the flooder, so this is what was attempted, not what arrived (the
    // receivers' own counts below say what arrived).
    let put = Arc::new(AtomicU64::new(0));
    let flooder = {
        let (stop, put, session) = (stop.clone(), put.clone(), session.clone());
        std::thread::spawn(move || {
            let mut junk = Junk(0x9E37_79B9_7F4A_7C15);
            let mut valid: Vec<(String, Vec<u8>)> = Vec::new();
            let mut k = 0u64;
            while !stop.load(Ordering::Relaxed) {
                while let Some(net::Inbound::Data { key, payload }) = rx.recv_timeout(Duration::ZERO) {
                    if valid.len() < 4096 && !payload.is_empty() {
                        valid.push((key, payload));
                    }
                }
                let Some(base) = valid.get((junk.next() % valid.len().max(1) as u64) as usize).cloned() else {
                    std::thread::sleep(Duration::from_millis(1));
                    continue;
                };
                // Replays go back on their own key; junk on any key of the run.
                let key = if k % 7 == 6 { base.0.clone() } else { targets[(k as usize) % targets.len()].clone() };
                let payload = junk.payload(k, &base.1);
                if session.put(&key, payload).congestion_control(CongestionControl::Drop).wait().is_ok() {
                    put.fetch_add(1, Ordering::Relaxed);
                }
                k += 1;
            }
        })
    };

    let agents = ["uavca-agent", "--run", run.as_str()];
    let mut peak = std::collections::BTreeMap::<String, u64>::new();
    let started = Instant::now();
    loop {
        let mut watch = vec![("world".to_string(), world.pid())];
        watch.extend(pids_of(&agents).into_iter().map(|p| (format!("agent pid {p}"), p)));
        for (who, pid) in watch {
            if let Some(rss) = rss_bytes(pid) {
                let e = peak.entry(who).or_default();
                *e = (*e).max(rss);
            }
        }
        if !world.running() {
            break;
        }
        assert!(started.elapsed() < T, "the flooded run did not finish within {T:?}");
        std::thread::sleep(Duration::from_millis(50));
    }
    stop.store(true, Ordering::Relaxed);
    flooder.join().unwrap();
    let (status, output) = world.wait_exit(T);
    assert!(status.success(), "the flooded run failed:\n{output}");

    let put = put.load(Ordering::Relaxed);
    let s = summary(&out);
    let max = peak.values().copied().max().unwrap_or(0);
    let world_dropped: u64 = s["wire_dropped"].as_object().map_or(0, |d| d.values().filter_map(|n| n.as_u64()).sum());
    let agents_dropped = agent_drops(&output);
    eprintln!(
        "RESULT flood: {put} hostile payloads put in {:.1} s; the world dropped {world_dropped} ({}); the agents dropped {agents_dropped:?}; peak RSS world {:.1} MB, largest agent {:.1} MB",
        started.elapsed().as_secs_f64(),
        s["wire_dropped"],
        peak.get("world").copied().unwrap_or(0) as f64 / 1e6,
        peak.iter().filter(|(w, _)| w.starts_with("agent")).map(|(_, r)| *r).max().unwrap_or(0) as f64 / 1e6,
    );
    assert!(put > 10_000, "the flood was too thin to mean anything: {put} payloads");
    assert!(peak.len() as u32 > VEHICLES, "RSS was sampled for the world and every agent: {peak:?}");
    assert!(max < RSS_LIMIT, "a process grew to {max} bytes under the flood: {peak:?}");
    // The flood arrived: junk on the world's keys (states, commands) is dropped
    // and counted there, junk on each agent's keys (truth, picture, admission)
    // by that agent, each about alike (the junk goes round the keys). A
    // receiver that counts nothing either never got the junk or let it through.
    // (Of the payloads put, zenoh drops many under congestion before they leave:
    // about 8 % reached the world and 2 % each agent when measured.)
    assert!(world_dropped >= 1000, "the world counted {world_dropped} drops of {put} payloads: {s}");
    assert_eq!(agents_dropped.len() as u32, VEHICLES, "every agent says what it dropped:\n{output}");
    let mean = agents_dropped.values().sum::<u64>() / VEHICLES as u64;
    for (id, n) in &agents_dropped {
        assert!(*n >= 200 && n * 3 >= mean, "agent {id} counted {n} drops (mean {mean}) of {put} payloads put");
    }
    assert!(read(&out, "trajectory.csv") == read(&sim, "trajectory.csv"), "the flood changed the flight");
}

/// Each agent's total of dropped payloads, from its closing line
/// (`run over; dropped: reason=n, ... id=k`).
fn agent_drops(log: &str) -> std::collections::BTreeMap<u32, u64> {
    log.lines()
        .filter_map(|line| {
            let (_, rest) = line.split_once("run over; dropped: ")?;
            let id = rest.split("id=").nth(1)?.split(|c: char| !c.is_ascii_digit()).next()?.parse().ok()?;
            let total = rest.split([',', ' ']).filter_map(|kv| kv.split_once('=')).filter(|(k, _)| *k != "id");
            Some((id, total.filter_map(|(_, n)| n.parse::<u64>().ok()).sum()))
        })
        .collect()
}
