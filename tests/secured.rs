//! Mutual TLS and per-vehicle access control, on loopback with certificates the
//! tests generate: a secured run flies exactly as the reference; no certificate
//! (or one from another CA) gets no session; a client holding agent 1's
//! certificate that forges every other message of vehicle 2 and of the world
//! changes nothing, while the same attack on a plain run does; an agent with
//! another vehicle's certificate is refused; plain TCP beyond loopback is refused.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};
use uavca_common::model::modes::Mode;
use uavca_common::proto::keys::Keys;
use uavca_common::proto::wire::{decode, encode, Admission, Control, Message};
use uavca_net::{self as net, SessionOptions, TlsFiles, Who};
use uavca_tests::*;
use zenoh::Wait;

const T: Duration = Duration::from_secs(60);

fn world() -> Command {
    Command::new(bin("uavca-world"))
}

/// A fresh certificate set for vehicles 0–7 in `dir`.
fn certs(dir: &Path) -> PathBuf {
    let o = output_within(world().arg("certs").arg("--out").arg(dir).args(["--ids", "0-7"]), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir.to_path_buf()
}

/// A folder `to` with the set's `ca.pem` and, of the set's files, each `from` under the name `as_`.
fn copied(set: &Path, to: &Path, files: &[(&str, &str)]) -> PathBuf {
    std::fs::create_dir_all(to).unwrap();
    std::fs::copy(set.join("ca.pem"), to.join("ca.pem")).unwrap();
    for (from, as_) in files {
        std::fs::copy(set.join(from), to.join(as_)).unwrap();
    }
    to.to_path_buf()
}

fn sim(scenario: &str, sets: &[&str], out: &Path) -> String {
    let mut cmd = world();
    cmd.arg("sim").arg(repo(scenario)).arg("--out").arg(out).arg("--force");
    for s in sets {
        cmd.args(["--set", s]);
    }
    let o = output_within(&mut cmd, T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    read(out, "trajectory.csv")
}

/// `uavca-world run` with `extra` flags; returns its folder's trajectory.
fn run(scenario: &str, sets: &[&str], extra: &[&str], out: &Path) -> String {
    let mut cmd = world();
    cmd.arg("run").arg(repo(scenario)).arg("--out").arg(out).arg("--force").args(extra);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let (status, output) = Proc::start(&mut cmd).wait_exit(T);
    assert!(status.success(), "run {scenario} {sets:?} {extra:?}:\n{output}");
    read(out, "trajectory.csv")
}

#[test]
fn a_secured_run_flies_exactly_as_the_reference() {
    let dir = tmp("secured-equal");
    // (No other test uses --secure, so the count of its private folders is ours to check.)
    let before = secure_folders();
    for sets in [vec![], vec!["link.delay=0.03"]] {
        let reference = sim("scenarios/paper-5.2.toml", &sets, &dir.join("sim"));
        let secured = run("scenarios/paper-5.2.toml", &sets, &["--secure"], &dir.join("run"));
        assert!(reference == secured, "{sets:?}: a secured run differs from sim");
    }
    assert!(secure_folders() <= before, "run --secure left its private certificate folder behind");
    // A realtime run completes over mutual TLS too, with the certificates of `certs`.
    let set = certs(&dir.join("certs"));
    let ep = free_endpoint().replace("tcp/", "tls/");
    let realtime = ["sim.clock=\"realtime\"", "sim.duration=2.0"];
    let tls = set.to_str().unwrap();
    run("scenarios/paper-5.2.toml", &realtime, &["--tls", tls, "--listen", &ep], &dir.join("rt"));
    assert!(summary(&dir.join("rt"))["ticks"].as_u64().unwrap() >= 150);
}

/// How many `run --secure` certificate folders exist in the temp folder now.
fn secure_folders() -> usize {
    let entries = std::fs::read_dir(std::env::temp_dir()).unwrap().flatten();
    entries.filter(|e| e.file_name().to_string_lossy().starts_with("uavca-secure-")).count()
}

/// Opens a client session to `ep` with `tls`, within `wait`.
fn client(ep: &str, tls: Option<TlsFiles>, wait: Duration) -> Result<zenoh::Session, net::NetError> {
    let options = SessionOptions { tls, ..Default::default() };
    net::open_within(net::client_config(ep, &options).unwrap(), wait, ep)
}

#[test]
fn without_a_certificate_of_the_run_there_is_no_session() {
    let dir = tmp("secured-nocert");
    let set = certs(&dir.join("certs"));
    let other = certs(&dir.join("other-ca"));
    let ep = free_endpoint().replace("tcp/", "tls/");
    let mut w = Proc::start(
        world()
            .arg("serve")
            .arg(repo("scenarios/paper-5.2.toml"))
            .args(["--tls", set.to_str().unwrap(), "--listen", &ep, "--join-timeout", "30", "--out"])
            .arg(dir.join("run")),
    );
    w.wait_line("serving run", T);
    // The positive control: agent 0's own certificate opens a session.
    assert!(client(&ep, Some(TlsFiles::in_dir(&set, Who::Agent(0))), T).is_ok());
    let plain = client(&ep, None, Duration::from_secs(3));
    assert!(plain.is_err(), "a client without a certificate opened a session");
    let foreign = client(&ep, Some(TlsFiles::in_dir(&other, Who::Agent(1))), Duration::from_secs(3));
    assert!(foreign.is_err(), "a certificate from another CA opened a session");
    let tcp = client(&ep.replace("tls/", "tcp/"), None, Duration::from_secs(3));
    assert!(tcp.is_err(), "plain TCP reached the secured router");
}

#[test]
fn a_router_presenting_an_agents_certificate_is_refused_by_the_agents() {
    let dir = tmp("secured-agent-as-server");
    let set = certs(&dir.join("certs"));
    // An impostor world: the run's CA and agent 1's key and certificate as its own.
    let impostor = copied(&set, &dir.join("impostor"), &[("agent-1.pem", "world.pem"), ("agent-1.key", "world.key")]);
    // On `localhost`, a name every certificate of the set carries: only the purpose tells them apart.
    let ep = free_endpoint().replace("tcp/127.0.0.1", "tls/localhost");
    let mut w = Proc::start(
        world()
            .arg("serve")
            .arg(repo("scenarios/paper-5.2.toml"))
            .args(["--tls", impostor.to_str().unwrap(), "--listen", &ep, "--join-timeout", "30", "--out"])
            .arg(dir.join("run")),
    );
    w.wait_line("serving run", T);
    // Agent 0 with the genuine set: an agent's certificate is for clients only
    // (no serverAuth purpose), so its TLS handshake with the impostor fails.
    let joined = client(&ep, Some(TlsFiles::in_dir(&set, Who::Agent(0))), Duration::from_secs(3));
    assert!(joined.is_err(), "an agent opened a session with a router presenting an agent's certificate");
    // The positive control: the genuine world's certificate serves.
    let genuine = copied(&set, &dir.join("genuine"), &[("world.pem", "world.pem"), ("world.key", "world.key")]);
    let ep2 = free_endpoint().replace("tcp/127.0.0.1", "tls/localhost");
    let mut w2 = Proc::start(
        world()
            .arg("serve")
            .arg(repo("scenarios/paper-5.2.toml"))
            .args(["--tls", genuine.to_str().unwrap(), "--listen", &ep2, "--join-timeout", "30", "--out"])
            .arg(dir.join("run2")),
    );
    w2.wait_line("serving run", T);
    assert!(client(&ep2, Some(TlsFiles::in_dir(&set, Who::Agent(0))), T).is_ok());
}

/// The attack: holding agent 1's certificate, on every truth of vehicle 1,
/// publish valid messages built with the project's own encoder on every key
/// that is not agent 1's: vehicle 2's command, state, truth, lockstep step,
/// picture and admission, the world's control, and a claim of vehicle 2.
/// Returns how many bursts were sent before the run ended, and how many
/// states of other agents it overheard.
fn attack(
    ep: &str,
    tls: Option<TlsFiles>,
    run: &str,
    stop: &std::sync::atomic::AtomicBool,
    ready: flume::Sender<()>,
) -> (u64, u64) {
    let session = client(ep, tls, T).expect("the attacker connects");
    let keys = Keys::new(run).unwrap();
    let (tx, rx) = net::inflow();
    let _heard = net::forward(&session, &keys.truth(1), &tx).unwrap();
    // Eavesdropping too: in a relay run no agent may hear the others' raw
    // states (alone, or in a tick's answer).
    let _eaves = net::forward(&session, &keys.state_all(), &tx).unwrap();
    let _eaves_answers = net::forward(&session, &keys.cmd_all(), &tx).unwrap();
    let _claim = session.liveliness().declare_token(keys.alive(2, "x")).wait().unwrap();
    // The world's token answers once the declarations above have reached the router (one link, in order).
    let replies = session.liveliness().get(keys.world()).timeout(T).wait().unwrap();
    assert!(replies.recv().is_ok_and(|r| r.result().is_ok()), "the attacker sees the world");
    let _ = ready.send(());
    let put = |key: String, m: &Message| {
        let _ = session.put(key, encode(m)).wait();
    };
    let (mut bursts, mut overheard) = (0, 0);
    // Our own forgeries of vehicle 2 come back to us locally: told apart by their exact bits.
    let mut forged_states = std::collections::HashSet::new();
    while !stop.load(std::sync::atomic::Ordering::Relaxed) {
        let Some(net::Inbound::Data { payload, .. }) = rx.recv_timeout(Duration::from_millis(200)) else { continue };
        let t = match decode(&payload) {
            // A relay tick brings the truth in a step (a direct realtime one alone).
            Ok(Message::Step { truth, .. } | Message::Truth(truth)) => truth,
            // Another agent's state, vehicle 2's genuine ones included.
            Ok(Message::State(s) | Message::StepReply { state: s, .. })
                if s.id != 1 && !forged_states.contains(&(s.tick, s.kin.x.to_bits())) =>
            {
                overheard += 1;
                continue;
            }
            _ => continue,
        };
        let mut truth = t;
        truth.id = 2;
        truth.kin.x += 3.0;
        let mut state = truth.report(Mode::Danger);
        state.kin.y -= 3.0;
        forged_states.insert((state.tick, state.kin.x.to_bits()));
        let mut next = truth;
        next.tick += 1;
        next.t = next.tick as f64 * 0.01;
        let command = uavca_common::proto::to_world::CommandReply {
            tick: t.tick,
            id: 2,
            decision: uavca_common::model::policy::decision::Decision {
                command: uavca_common::model::dynamics::Command { omega: 5.0, v: 5.0 },
                mode: Mode::Danger,
                events: Vec::new(),
            },
        };
        put(keys.cmd(2), &Message::Command(command.clone()));
        put(keys.cmd(2), &Message::StepReply { state, command });
        put(keys.state(2), &Message::State(state));
        put(keys.truth(2), &Message::Truth(next));
        put(keys.truth(2), &Message::Step { truth: next, picture: vec![state] });
        put(keys.picture(2), &Message::Picture { tick: t.tick, states: vec![state] });
        put(
            keys.admission(2),
            &Message::Admission(Admission { id: 2, session: "x".into(), refused: Some("forged".into()) }),
        );
        if t.tick > 20 {
            put(keys.control(), &Message::Control(Control::End));
        }
        bursts += 1;
    }
    (bursts, overheard)
}

/// One `uavca-agent` per id for run `run` at `ep`, with `--tls certs` if given.
fn agents(ep: &str, run: &str, ids: std::ops::Range<u32>, certs: Option<&Path>, wait: &str) -> Vec<Proc> {
    ids.map(|id| {
        let mut cmd = Command::new(bin("uavca-agent"));
        cmd.args(["--id", &id.to_string(), "--connect", ep, "--run", run, "--wait", wait]);
        if let Some(dir) = certs {
            cmd.arg("--tls").arg(dir);
        }
        Proc::start(&mut cmd)
    })
    .collect()
}

/// Sets the flag when dropped, so the attacker thread stops also when an assertion fails.
struct StopOnDrop<'a>(&'a std::sync::atomic::AtomicBool);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

/// Where an attacked run's sessions meet: the world's own router, or a
/// separate `uavca-world router` (started with these extra flags) that the
/// world joins as a client.
enum Via<'a> {
    Embedded,
    Router(&'a [String]),
}

/// Serves circle-8 (1 s) in lockstep as run `run_name`; the attacker is
/// connected and listening before the agents start. Returns the trajectory
/// (`None` if the world failed) and what the attacker did: bursts sent,
/// states overheard.
fn attacked_run(
    dir: &Path,
    certs: Option<&Path>,
    attacker_tls: Option<TlsFiles>,
    tick_timeout: &str,
    (run_name, via): (&str, Via),
) -> (Option<String>, (u64, u64)) {
    let scheme = if certs.is_some() { "tls/" } else { "tcp/" };
    let ep = free_endpoint().replace("tcp/", scheme);
    let mut serve = world();
    serve.arg("serve").arg(repo("scenarios/circle-8.toml")).args(["--run", run_name]);
    let _router = match via {
        Via::Embedded => {
            serve.args(["--listen", &ep]);
            None
        }
        Via::Router(extra) => {
            let mut router = Proc::start(world().args(["router", "--listen", &ep, "--for", "120"]).args(extra));
            router.wait_line("zenoh router listening", T);
            serve.args(["--connect", &ep]);
            Some(router)
        }
    };
    serve.args(["--set", "sim.duration=1.0", "--join-timeout", "10", "--tick-timeout", tick_timeout, "--out"]).arg(dir);
    if let Some(c) = certs {
        serve.arg("--tls").arg(c);
    }
    let mut w = Proc::start(&mut serve);
    w.wait_line("serving run", T);
    let stop = std::sync::atomic::AtomicBool::new(false);
    let (ready_tx, ready_rx) = flume::bounded(1);
    std::thread::scope(|s| {
        let attacker = s.spawn(|| attack(&ep, attacker_tls, run_name, &stop, ready_tx));
        let stopper = StopOnDrop(&stop);
        ready_rx.recv_timeout(T).expect("the attacker is connected and subscribed");
        let mut fleet = agents(&ep, run_name, 0..8, certs, "30");
        let (status, output) = w.wait_exit(T);
        drop(stopper);
        for a in &mut fleet {
            a.kill();
        }
        eprintln!("world exit {status}");
        let trajectory = status.success().then(|| read(dir, "trajectory.csv"));
        if certs.is_some() {
            assert!(status.success(), "the secured run failed under attack:\n{output}");
        }
        (trajectory, attacker.join().unwrap())
    })
}

/// A secured run attacked by agent 1's certificate flew as the reference and
/// its books show nothing forged got through: no state replaced by the truth
/// (which the trajectory alone would not show), no message dropped for its
/// key, no agent silenced, no raw state overheard.
fn assert_untouched(dir: &Path, reference: &str, (flown, (bursts, overheard)): (Option<String>, (u64, u64))) {
    assert!(bursts > 50, "the attack ran throughout: {bursts} bursts");
    assert!(flown.as_deref() == Some(reference), "a forged message changed the secured flight");
    assert_eq!(overheard, 0, "agent 1's certificate overheard other agents' raw states");
    let books = summary(dir);
    assert_eq!(books["commands"]["states_mismatched"], 0, "{books}");
    assert_eq!(books["commands"]["missing"], 0, "a forged admission or End silenced an agent: {books}");
    for reason in ["id_mismatch", "unexpected_message", "not_admitted", "unknown_id"] {
        assert!(books["wire_dropped"].get(reason).is_none(), "a forgery reached the world ({reason}): {books}");
    }
}

#[test]
fn forged_messages_from_agent_1_change_nothing_when_secured() {
    let dir = tmp("secured-attack");
    let set = certs(&dir.join("certs"));
    let reference = sim("scenarios/circle-8.toml", &["sim.duration=1.0"], &dir.join("sim"));
    let started = Instant::now();
    let run_name = format!("attacked{}", std::process::id());
    let attacker = || Some(TlsFiles::in_dir(&set, Who::Agent(1)));
    let secured = attacked_run(&dir.join("secured"), Some(&set), attacker(), "2", (&run_name, Via::Embedded));
    eprintln!("secured: {} bursts of 8 forged messages in {:.1} s", secured.1 .0, started.elapsed().as_secs_f64());
    assert_untouched(&dir.join("secured"), &reference, secured);
    // The same attack on a plain run is real: it changes the flight, or stops it.
    // (Its claim of vehicle 2 comes first and is admitted; that "agent" never
    // answers, so each phase waits out its timeout: keep that short here.)
    let (plain, (bursts, overheard)) = attacked_run(&dir.join("plain"), None, None, "0.05", (&run_name, Via::Embedded));
    eprintln!(
        "plain: {bursts} bursts, {overheard} states overheard, run {}",
        if plain.is_some() { "completed" } else { "failed" }
    );
    assert!(overheard > 0, "without TLS anyone hears the raw states");
    // The control must show the attack itself at work, not merely a failed run.
    let plain = plain.expect("the plain run flies to its end under attack (its agents leave on the forged End)");
    assert!(plain != reference, "the attack did nothing even without TLS: the test proves nothing");
    let books = summary(&dir.join("plain"));
    assert!(books["commands"]["missing"].as_u64().unwrap() > 0, "the forged End silenced no agent: {books}");
}

#[test]
fn an_agent_with_another_vehicles_certificate_is_refused() {
    let dir = tmp("secured-imposter");
    let set = certs(&dir.join("certs"));
    // A folder where "agent 2" holds agent 1's certificate and key.
    let fake = copied(&set, &dir.join("fake"), &[("agent-1.pem", "agent-2.pem"), ("agent-1.key", "agent-2.key")]);
    let ep = free_endpoint().replace("tcp/", "tls/");
    let tls = set.to_str().unwrap();
    let mut w = Proc::start(
        world()
            .arg("serve")
            .arg(repo("scenarios/paper-5.2.toml"))
            .args(["--tls", tls, "--listen", &ep, "--run", "imposter", "--join-timeout", "60", "--out"])
            .arg(dir.join("run")),
    );
    w.wait_line("serving run", T);
    let mut imposter = agents(&ep, "imposter", 2..3, Some(&fake), "3");
    let (status, out) = imposter[0].wait_exit(T);
    assert!(!status.success(), "the imposter was admitted:\n{out}");
    assert!(out.contains("did not admit vehicle 2"), "{out}");
    let mut real = agents(&ep, "imposter", 0..3, Some(&set), "30");
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    for a in &mut real {
        let (s, o) = a.wait_exit(T);
        assert!(s.success(), "{o}");
    }
    assert!(read(&dir.join("run"), "trajectory.csv") == sim("scenarios/paper-5.2.toml", &[], &dir.join("sim")));
}

#[test]
fn plain_tcp_beyond_loopback_is_refused_with_the_way_to_secure_it() {
    let port = free_endpoint().rsplit(':').next().unwrap().to_string();
    // Every spelling of "beyond loopback": the unspecified addresses of both
    // families, documentation-range addresses (refused before any bind, so
    // nothing is ever sent there), a host name, an interface suffix.
    let hosts = ["0.0.0.0", "[::]", "192.0.2.7", "[2001:db8::7]", "example.invalid", "[::ffff:0.0.0.0]"];
    let mut listens: Vec<String> = hosts.iter().map(|h| format!("tcp/{h}:{port}")).collect();
    listens.push(format!("tcp/0.0.0.0:{port}#iface=lo"));
    for listen in listens {
        let scenario = repo("scenarios/paper-5.2.toml");
        for cmd in [
            world().arg("serve").arg(&scenario).args(["--listen", &listen]),
            world().arg("run").arg(&scenario).args(["--listen", &listen]),
            world().args(["router", "--listen", &listen]),
        ] {
            let o = output_within(cmd, T);
            assert!(!o.status.success(), "--listen {listen} accepted");
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(err.trim().lines().count(), 1, "{err}");
            assert!(err.contains("--tls") && err.contains("uavca-world certs") && err.contains("--insecure"), "{err}");
        }
    }
    // --insecure is accepted (the refusal is a default, not a wall); the
    // namespace test flies a run that way on an address of its own network.
}

#[test]
fn the_direct_link_flows_agent_to_agent_under_access_control() {
    let dir = tmp("secured-direct");
    let set = certs(&dir.join("certs"));
    let ep = free_endpoint().replace("tcp/", "tls/");
    let run_name = format!("direct{}", std::process::id());
    // Three agents keep this test light on a shared machine (eight crashed a
    // process before vendor/zenoh-link-tls fixed zenoh #2557).
    let sets = ["sim.clock=\"realtime\"", "link.mode=\"direct\"", "sim.duration=2.0"];
    let mut cmd = world();
    cmd.arg("run").arg(repo("scenarios/paper-5.2.toml")).args(["--tls", set.to_str().unwrap(), "--listen", &ep]);
    cmd.args(["--run", &run_name, "--out"]).arg(dir.join("run"));
    for s in sets {
        cmd.args(["--set", s]);
    }
    let mut w = Proc::start(&mut cmd);
    // A listener holding agent 2's certificate: what the router lets an agent hear of the others.
    let session = client(&ep, Some(TlsFiles::in_dir(&set, Who::Agent(2))), T).expect("agent 2's certificate connects");
    let (tx, rx) = net::inflow();
    let _states = net::forward(&session, &Keys::new(&run_name).unwrap().state_all(), &tx).unwrap();
    let mut heard = std::collections::BTreeMap::<u32, u64>::new();
    while let Some(net::Inbound::Data { payload, .. }) = rx.recv_timeout(Duration::from_secs(3)) {
        if let Ok(Message::State(s)) = decode(&payload) {
            *heard.entry(s.id).or_default() += 1;
        }
    }
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    assert_eq!(summary(&dir.join("run"))["link"]["delivered"], 0, "the world relayed nothing");
    eprintln!("states heard agent to agent, by sender: {heard:?}");
    let senders = heard.iter().filter(|(id, n)| **id != 2 && **n > 20).count();
    assert_eq!(senders, 2, "the agents' states flowed to another agent under access control: {heard:?}");
}

/// A router the world joins as a client, enforcing the run's rules with the
/// world as a remote subject: `uavca-world router --tls --scenario`, or
/// zenohd-style from the config `uavca-world acl` prints. The same attack as
/// on the embedded router, through each: nothing forged gets through.
#[test]
fn a_separate_router_enforces_the_rules_with_the_world_as_a_client() {
    let dir = tmp("secured-router");
    let set = certs(&dir.join("certs"));
    let tls = set.to_str().unwrap();
    let scenario = repo("scenarios/circle-8.toml");
    let reference = sim("scenarios/circle-8.toml", &["sim.duration=1.0"], &dir.join("sim"));
    let acl = output_within(world().arg("acl").arg(&scenario).args(["--tls", tls, "--run", "joined"]), T);
    assert!(acl.status.success(), "{}", String::from_utf8_lossy(&acl.stderr));
    let config = dir.join("zenohd.json5");
    std::fs::write(&config, &acl.stdout).unwrap();
    let routers: [Vec<String>; 2] = [
        ["--tls", tls, "--scenario", scenario.to_str().unwrap(), "--run", "joined"].map(String::from).to_vec(),
        vec!["--zenoh-config".into(), config.to_str().unwrap().into()],
    ];
    for (i, extra) in routers.iter().enumerate() {
        let out = dir.join(format!("run{i}"));
        let attacker = Some(TlsFiles::in_dir(&set, Who::Agent(1)));
        let flown = attacked_run(&out, Some(&set), attacker, "2", ("joined", Via::Router(extra)));
        eprintln!("router {extra:?}: {} bursts", flown.1 .0);
        assert_untouched(&out, &reference, flown);
    }
}
