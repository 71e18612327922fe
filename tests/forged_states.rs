//! A hostile client on the world's router publishes forged states for vehicle
//! 1 throughout a realtime relay run: the world checks every state against the
//! truth before the relay forwards it, so no neighbour's picture ever holds one.
//! Loopback, a free port, multicast scouting off, every process reaped by its guard.

use std::process::Command;
use std::time::{Duration, Instant};
use uavca_common::proto::keys::Keys;
use uavca_common::proto::to_world::StateReport;
use uavca_common::proto::wire::{decode, encode, Message};
use uavca_net as net;
use uavca_tests::*;
use zenoh::Wait;

const T: Duration = Duration::from_secs(60);
/// Forged states claim vehicle 1 is this far east of where it is.
const OFFSET: f64 = 500.0;

#[test]
fn forged_states_never_reach_a_neighbour_in_a_realtime_relay_run() {
    let dir = tmp("forged");
    let ep = free_endpoint();
    let run = format!("forged{}", std::process::id());
    let mut world = Proc::start(
        Command::new(bin("uavca-world"))
            .arg("run")
            .arg(repo("scenarios/circle-8.toml"))
            .args(["--set", "sim.clock=\"realtime\"", "--set", "sim.duration=3.0", "--set", "link.delay=0.02"])
            .args(["--listen", &ep, "--run", &run, "--out"])
            .arg(&dir),
    );
    let keys = Keys::new(&run).unwrap();
    let session = net::open_within(net::client_config(&ep, &Default::default()).unwrap(), T, &ep)
        .expect("the hostile client connects");
    let (tx, rx) = net::inflow();
    // A realtime relay tick hands each agent its truth and its picture in one step.
    let _steps = net::forward(&session, &keys.truth_all(), &tx).unwrap();
    let forger = net::tick_publisher(&session, keys.state(1), true).unwrap();
    world.wait_line("roster complete", T);

    // On every truth of vehicle 1, answer first with a forged state of the same tick.
    let (mut forged, mut heard, mut lies_heard) = (0u64, 0u64, 0u64);
    let deadline = Instant::now() + T;
    while Instant::now() < deadline {
        let Some(net::Inbound::Data { key, payload }) = rx.recv_timeout(Duration::from_secs(2)) else { break };
        let (truth, states) = match decode(&payload) {
            Ok(Message::Step { truth, picture }) => (truth, picture),
            Ok(Message::Truth(t)) => (t, vec![]),
            _ => continue,
        };
        if truth.id == 1 {
            let mut lie: StateReport = truth.report(uavca_common::model::modes::Mode::Safe);
            lie.kin.x += OFFSET;
            forger.put(encode(&Message::State(lie))).wait().unwrap();
            forged += 1;
        } else if !key.ends_with("/1") {
            for s in states.iter().filter(|s| s.id == 1) {
                heard += 1;
                lies_heard += (s.kin.x > OFFSET / 2.0) as u64;
            }
        }
    }
    let (status, out) = world.wait_exit(T);
    assert!(status.success(), "{out}");
    let s = summary(&dir);
    let mismatched = s["commands"]["states_mismatched"].as_u64().unwrap();
    eprintln!("forged {forged}, world counted {mismatched} mismatched, neighbours heard vehicle 1 {heard} times, {lies_heard} lies");
    assert!(forged > 100, "the attack ran: {forged} forged states");
    assert!(mismatched > 0, "forged states reached the world and were caught");
    assert!(heard > 100, "neighbours heard vehicle 1: {heard}");
    assert_eq!(lies_heard, 0, "a neighbour's picture held a forged state");
}
