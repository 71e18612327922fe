//! World and agents on separate "hosts": network namespaces joined by a veth
//! pair that the test creates (and deletes on drop). Needs root and iproute2;
//! without them the test says so loudly and skips.

use std::collections::BTreeMap;
use std::process::Command;
use std::time::Duration;
use uavca_tests::*;

const T: Duration = Duration::from_secs(90);

/// Two namespaces, `world` and `agents`, with `world_ip` reachable from `agents`.
struct Hosts {
    world: String,
    agents: String,
    world_ip: String,
    /// The world's end of the veth pair: setting it down cuts the link.
    world_if: String,
    /// One namespace test at a time: their bounds are timings (a lease, a
    /// stale time) that two realtime swarms on 2 cores would blur.
    _serial: std::sync::MutexGuard<'static, ()>,
}

static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

impl Hosts {
    /// `tag` (0..=9) keeps the namespaces, interfaces and subnets of tests running at once apart.
    fn create(tag: u32) -> Result<Hosts, String> {
        let pid = std::process::id();
        let (world, agents) = (format!("uavca-w{pid}-{tag}"), format!("uavca-a{pid}-{tag}"));
        let (vw, va) = (format!("uvw{}{tag}", pid % 100_000), format!("uva{}{tag}", pid % 100_000));
        let (a, b) = (200 + pid % 50, ((pid / 50) % 25) * 10 + tag);
        let hosts = Hosts {
            world: world.clone(),
            agents: agents.clone(),
            world_ip: format!("10.{a}.{b}.1"),
            world_if: vw.clone(),
            // A test that panicked holding it poisoned it; the next one may still run.
            _serial: SERIAL.lock().unwrap_or_else(|e| e.into_inner()),
        };
        let steps: Vec<Vec<String>> = vec![
            vec!["netns".into(), "add".into(), world.clone()],
            vec!["netns".into(), "add".into(), agents.clone()],
            vec![
                "link".into(),
                "add".into(),
                vw.clone(),
                "type".into(),
                "veth".into(),
                "peer".into(),
                "name".into(),
                va.clone(),
            ],
            vec!["link".into(), "set".into(), vw.clone(), "netns".into(), world.clone()],
            vec!["link".into(), "set".into(), va.clone(), "netns".into(), agents.clone()],
            vec![
                "-n".into(),
                world.clone(),
                "addr".into(),
                "add".into(),
                format!("10.{a}.{b}.1/24"),
                "dev".into(),
                vw.clone(),
            ],
            vec![
                "-n".into(),
                agents.clone(),
                "addr".into(),
                "add".into(),
                format!("10.{a}.{b}.2/24"),
                "dev".into(),
                va.clone(),
            ],
            vec!["-n".into(), world.clone(), "link".into(), "set".into(), vw, "up".into()],
            vec!["-n".into(), agents.clone(), "link".into(), "set".into(), va, "up".into()],
            vec!["-n".into(), world.clone(), "link".into(), "set".into(), "lo".into(), "up".into()],
            vec!["-n".into(), agents.clone(), "link".into(), "set".into(), "lo".into(), "up".into()],
        ];
        for step in steps {
            let out = Command::new("ip").args(&step).output().map_err(|e| format!("running ip: {e}"))?;
            if !out.status.success() {
                return Err(format!("ip {}: {}", step.join(" "), String::from_utf8_lossy(&out.stderr).trim()));
            }
        }
        Ok(hosts)
    }

    fn exec(&self, ns: &str, bin_name: &str) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", ns]).arg(bin(bin_name));
        c
    }
}

/// One more host, joined to the world's namespace by a veth pair of its own
/// (so its link can be cut without touching the other agents').
struct Spoke {
    ns: String,
    /// The world's address on this spoke's link.
    world_ip: String,
    /// The world's end of this spoke's veth pair.
    world_if: String,
}

fn ip(args: &[&str]) -> Result<(), String> {
    let out = Command::new("ip").args(args).output().map_err(|e| format!("running ip: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!("ip {}: {}", args.join(" "), String::from_utf8_lossy(&out.stderr).trim()))
    }
}

impl Hosts {
    /// A third namespace on its own link to the world (subnet `10.{a-50}.{b}.0/24`).
    fn add_spoke(&self, tag: u32) -> Result<Spoke, String> {
        let pid = std::process::id();
        let ns = format!("uavca-s{pid}-{tag}");
        let (vw, vs) = (format!("usw{}{tag}", pid % 100_000), format!("uss{}{tag}", pid % 100_000));
        let (a, b) = (150 + pid % 50, ((pid / 50) % 25) * 10 + tag);
        let (world_ip, spoke_ip) = (format!("10.{a}.{b}.1"), format!("10.{a}.{b}.2"));
        let spoke = Spoke { ns: ns.clone(), world_ip: world_ip.clone(), world_if: vw.clone() };
        ip(&["netns", "add", &ns])?;
        ip(&["link", "add", &vw, "type", "veth", "peer", "name", &vs])?;
        ip(&["link", "set", &vw, "netns", &self.world])?;
        ip(&["link", "set", &vs, "netns", &ns])?;
        ip(&["-n", &self.world, "addr", "add", &format!("{world_ip}/24"), "dev", &vw])?;
        ip(&["-n", &ns, "addr", "add", &format!("{spoke_ip}/24"), "dev", &vs])?;
        ip(&["-n", &self.world, "link", "set", &vw, "up"])?;
        ip(&["-n", &ns, "link", "set", &vs, "up"])?;
        ip(&["-n", &ns, "link", "set", "lo", "up"])?;
        Ok(spoke)
    }
}

impl Drop for Spoke {
    fn drop(&mut self) {
        let _ = Command::new("ip").args(["netns", "del", &self.ns]).output();
    }
}

impl Drop for Hosts {
    fn drop(&mut self) {
        for ns in [&self.world, &self.agents] {
            let _ = Command::new("ip").args(["netns", "del", ns]).output();
        }
    }
}

/// The namespaces, or `None` (said loudly) where this machine cannot make them:
/// not root, or no iproute2. Any other failure is a test failure.
fn hosts_or_skip(test: &str, tag: u32) -> Option<Hosts> {
    let root = Command::new("id").arg("-u").output().is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    let ip = Command::new("ip").arg("-V").output().is_ok_and(|o| o.status.success());
    if !root || !ip {
        eprintln!("\n*** SKIPPED {test}: network namespaces need root and iproute2 (root: {root}, ip: {ip}) ***\n");
        return None;
    }
    Some(Hosts::create(tag).unwrap_or_else(|e| panic!("creating network namespaces: {e}")))
}

/// Flies paper-5.2 with the world in one namespace and its agents in the
/// other: mutual TLS with the certificates in `tls`, or plain TCP (which
/// beyond loopback needs `--insecure`; here the link is the test's own veth pair).
fn fly_across(h: &Hosts, sets: &[&str], out: &std::path::Path, tls: Option<&std::path::Path>) -> serde_json::Value {
    let ep = format!("{}/{}:7447", if tls.is_some() { "tls" } else { "tcp" }, h.world_ip);
    let security: Vec<std::ffi::OsString> = match tls {
        Some(dir) => vec!["--tls".into(), dir.into()],
        None => vec!["--insecure".into()],
    };
    let mut serve = h.exec(&h.world, "uavca-world");
    serve.arg("serve").arg(repo("scenarios/paper-5.2.toml")).args([
        "--listen",
        &ep,
        "--run",
        "hosts",
        "--join-timeout",
        "60",
    ]);
    serve.args(&security);
    for s in sets {
        serve.args(["--set", s]);
    }
    let mut w = Proc::start(serve.arg("--out").arg(out));
    w.wait_line("serving run", T);
    let mut agents: Vec<Proc> = (0..3)
        .map(|id| {
            Proc::start(
                h.exec(&h.agents, "uavca-agent")
                    .args(["--id", &id.to_string(), "--connect", &ep, "--run", "hosts"])
                    .args(tls.map(|d| vec![std::ffi::OsString::from("--tls"), d.into()]).unwrap_or_default()),
            )
        })
        .collect();
    let (status, output) = w.wait_exit(T);
    assert!(status.success(), "{output}");
    for a in &mut agents {
        let (s, o) = a.wait_exit(T);
        assert!(s.success(), "{o}");
    }
    summary(out)
}

#[test]
fn lockstep_across_hosts_equals_the_reference() {
    let Some(h) = hosts_or_skip("lockstep_across_hosts_equals_the_reference", 1) else { return };
    let dir = tmp("netns-lockstep");
    let s = fly_across(&h, &["link.delay=0.03"], &dir.join("run"), None);
    assert_eq!(s["arrived"], 3);
    assert!(
        sim_trajectory(&dir, &["link.delay=0.03"]) == read(&dir.join("run"), "trajectory.csv"),
        "agents on another host changed the flight"
    );
}

/// The reference flight of paper-5.2 with `sets`, flown by `sim` into `dir/sim`.
fn sim_trajectory(dir: &std::path::Path, sets: &[&str]) -> String {
    let mut cmd = Command::new(bin("uavca-world"));
    cmd.arg("sim").arg(repo("scenarios/paper-5.2.toml")).arg("--out").arg(dir.join("sim"));
    for s in sets {
        cmd.args(["--set", s]);
    }
    let o = output_within(&mut cmd, T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    read(&dir.join("sim"), "trajectory.csv")
}

#[test]
fn secured_lockstep_across_hosts_equals_the_reference() {
    let Some(h) = hosts_or_skip("secured_lockstep_across_hosts_equals_the_reference", 3) else { return };
    let dir = tmp("netns-secured");
    let certs = dir.join("certs");
    let o = output_within(
        Command::new(bin("uavca-world")).arg("certs").arg("--out").arg(&certs).args([
            "--ids",
            "0-2",
            "--host",
            &h.world_ip,
        ]),
        T,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Plain TCP to the world's host is refused without --insecure: the deployment is secured by default.
    let refused = output_within(
        h.exec(&h.world, "uavca-world")
            .arg("serve")
            .arg(repo("scenarios/paper-5.2.toml"))
            .args(["--listen", &format!("tcp/{}:7447", h.world_ip)]),
        T,
    );
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--tls"));
    let s = fly_across(&h, &["link.delay=0.03"], &dir.join("run"), Some(&certs));
    assert_eq!(s["arrived"], 3);
    assert!(
        sim_trajectory(&dir, &["link.delay=0.03"]) == read(&dir.join("run"), "trajectory.csv"),
        "a secured run across hosts changed the flight"
    );
}

#[test]
fn direct_link_across_hosts_flies_in_realtime() {
    let Some(h) = hosts_or_skip("direct_link_across_hosts_flies_in_realtime", 2) else { return };
    let dir = tmp("netns-direct");
    // Direct link: agents hear each other on Zenoh, no world in the path; the real network is the delay.
    let s = fly_across(&h, &["sim.clock=\"realtime\"", "link.mode=\"direct\""], &dir.join("run"), None);
    assert_eq!(s["arrived"], 3, "{s}");
    let (sim_time, wall) = (s["sim_time"].as_f64().unwrap(), s["wall_seconds"].as_f64().unwrap());
    assert!((wall - sim_time).abs() / sim_time < 0.05, "realtime pace: {sim_time} s of ticks in {wall} s");
    // Neighbour states came agent to agent: the world relayed nothing.
    assert_eq!(s["link"]["delivered"], 0, "{s}");
    // A realtime tick is 10 ms; on a shared 2-core machine a few miss (late, held): allow a tenth.
    let ticks = s["ticks"].as_u64().unwrap();
    assert!(s["commands"]["missing"].as_u64().unwrap() * 10 < ticks, "{s}");
    // Avoidance worked over the real link (near-zero delay on a veth pair).
    assert!(s["min_vehicle_separation"].as_f64().unwrap() > 0.9, "{s}");
}

#[test]
fn agents_leave_within_the_lease_when_their_world_dies_behind_a_cut_link() {
    let Some(h) = hosts_or_skip("agents_leave_within_the_lease_when_their_world_dies_behind_a_cut_link", 5) else {
        return;
    };
    let dir = tmp("netns-dead-world");
    let ep = format!("tcp/{}:7447", h.world_ip);
    let run = "deadworld";
    let mut serve = h.exec(&h.world, "uavca-world");
    serve.arg("serve").arg(repo("scenarios/circle-8.toml")).args([
        "--set",
        "sim.clock=\"realtime\"",
        "--set",
        "sim.duration=60.0",
        "--listen",
        &ep,
        "--insecure",
        "--run",
        run,
        "--join-timeout",
        "60",
        "--out",
    ]);
    let mut w = Proc::start(serve.arg(dir.join("run")));
    w.wait_line("serving run", T);
    let _agents: Vec<Proc> = (0..8)
        .map(|id| {
            Proc::start(h.exec(&h.agents, "uavca-agent").args([
                "--id",
                &id.to_string(),
                "--connect",
                &ep,
                "--run",
                run,
            ]))
        })
        .collect();
    w.wait_line("tick 50", T);
    let needles = ["uavca-agent", "--run", run];
    assert_eq!(count_processes(&needles), 8);
    // The link goes first, so no FIN or RST reaches the agents: only the lease can tell them.
    let cut = Command::new("ip").args(["-n", &h.world, "link", "set", &h.world_if, "down"]).output().unwrap();
    assert!(cut.status.success(), "{}", String::from_utf8_lossy(&cut.stderr));
    let killed = std::time::Instant::now();
    w.kill();
    assert!(eventually(Duration::from_secs(15), || count_processes(&needles) == 0), "agents outlived their world");
    let gone = killed.elapsed();
    eprintln!(
        "RESULT agents on another host gone {:.2} s after their world died behind a cut link (lease 2 s)",
        gone.as_secs_f64()
    );
    // 2.0 s (the lease). It took 3.1-3.6 s in about one run in four while
    // the agents closed their sessions on the way out (zenoh undeclaring over
    // a dead link); they now close in the background.
    assert!(gone < Duration::from_secs(3), "agents took {gone:?} to leave");
}

/// A realtime circle-8 run served from the world's namespace on every
/// address of it, with vehicle 3's agent on `lone`'s host and the others on
/// the agents' host. Returns the world and the eight agents.
fn serve_with_a_lone_agent(
    h: &Hosts,
    lone: &Spoke,
    out: &std::path::Path,
    run: &str,
    sets: &[String],
    lease: &str,
) -> (Proc, Vec<Proc>) {
    let mut serve = h.exec(&h.world, "uavca-world");
    serve.arg("serve").arg(repo("scenarios/circle-8.toml")).args(["--set", "sim.clock=\"realtime\""]);
    for s in sets {
        serve.args(["--set", s]);
    }
    serve.args([
        "--listen",
        "tcp/0.0.0.0:7447",
        "--insecure",
        "--lease",
        lease,
        "--run",
        run,
        "--join-timeout",
        "60",
        "--out",
    ]);
    let mut w = Proc::start(serve.arg(out));
    w.wait_line("serving run", T);
    let agent = |ns: &str, world_ip: &str, id: u32| {
        // Info from the agent: the neighbours it forgets and hears again.
        Proc::start(h.exec(ns, "uavca-agent").env("RUST_LOG", "uavca_agent=info").args([
            "--id",
            &id.to_string(),
            "--connect",
            &format!("tcp/{world_ip}:7447"),
            "--run",
            run,
            "--lease",
            lease,
        ]))
    };
    let agents = (0..8)
        .map(|id| if id == 3 { agent(&lone.ns, &lone.world_ip, id) } else { agent(&h.agents, &h.world_ip, id) })
        .collect();
    (w, agents)
}

/// The tick numbers of `kind` events of vehicle `id` in a run folder.
fn event_ticks(dir: &std::path::Path, id: u32, kind: &str) -> Vec<u64> {
    read(dir, "events.csv")
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(2) == Some(&id.to_string()) && l.split(',').nth(3) == Some(kind))
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

/// What an agent's log says of a neighbour: the sim times it forgot it (with
/// how long it had been silent), and the sim times it heard it again.
type Roster = (Vec<(f64, f64)>, Vec<f64>);

/// [`Roster`] of neighbour `id` in an agent's log.
fn roster_of(log: &str, id: u32) -> Roster {
    let forgotten = format!("neighbour {id} forgotten at t=");
    let again = format!("neighbour {id} heard again at t=");
    let number = |s: &str| s.split(' ').next().and_then(|x| x.parse::<f64>().ok()).expect("seconds");
    let mut forgot = Vec::new();
    let mut heard_again = Vec::new();
    for line in log.lines() {
        if let Some(at) = line.find(&forgotten) {
            let rest = &line[at + forgotten.len()..];
            let silent = rest.split("not heard for ").nth(1).map(number).expect("a silence");
            forgot.push((number(rest), silent));
        } else if let Some(at) = line.find(&again) {
            heard_again.push(number(&line[at + again.len()..]));
        }
    }
    (forgot, heard_again)
}

/// The vehicles within `range` of vehicle `id` at every tick of `from..=to`.
fn near_all_along(dir: &std::path::Path, id: u32, from: u64, to: u64, range: f64) -> Vec<u32> {
    let mut at: BTreeMap<u64, BTreeMap<u32, (f64, f64)>> = BTreeMap::new();
    for line in read(dir, "trajectory.csv").lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let tick: u64 = f[0].parse().unwrap();
        if (from..=to).contains(&tick) {
            at.entry(tick).or_default().insert(f[2].parse().unwrap(), (f[3].parse().unwrap(), f[4].parse().unwrap()));
        }
    }
    let others: Vec<u32> = (0..8).filter(|&j| j != id).collect();
    others
        .into_iter()
        .filter(|j| {
            at.values().all(|p| match (p.get(&id), p.get(j)) {
                (Some(a), Some(b)) => (a.0 - b.0).hypot(a.1 - b.1) < range,
                _ => false,
            })
        })
        .collect()
}

/// Cuts vehicle 3's agent off for 1 s in the middle of a realtime run on `link`:
/// the link outlives the cut (lease 4 s), the gap is recorded as held
/// commands, and the same agent process flies on when the link is back.
/// Direct link: its neighbours forget it after `stale_after` (0.5 s) and hear
/// it again. Relay: the world stands in for its state with the truth, so no
/// neighbour loses it.
fn partition(tag: u32, link: &str) {
    let test = format!("a_1_s_partition_of_one_agent_is_survived_{link}");
    let Some(h) = hosts_or_skip(&test, tag) else { return };
    let lone = h.add_spoke(tag).unwrap_or_else(|e| panic!("creating the third namespace: {e}"));
    let dir = tmp(&format!("netns-partition-{link}"));
    let run = format!("cut{link}");
    let sets = ["sim.duration=6.0".to_string(), format!("link.mode=\"{link}\"")];
    // A lease of 4 s: the 1 s cut is well inside it. With 2 s, TCP's retransmission
    // backoff after the cut (the next try 1.4 or 3 s after it began) let the
    // lease run out in one of two suite runs here, although the link was back at 1 s.
    let (mut w, mut agents) = serve_with_a_lone_agent(&h, &lone, &dir.join("run"), &run, &sets, "4");
    w.wait_line("tick 100", T);
    ip(&["-n", &h.world, "link", "set", &lone.world_if, "down"]).unwrap();
    let cut = std::time::Instant::now();
    std::thread::sleep(Duration::from_secs(1));
    ip(&["-n", &h.world, "link", "set", &lone.world_if, "up"]).unwrap();
    let cut_for = cut.elapsed();
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    let logs: Vec<String> = agents
        .iter_mut()
        .enumerate()
        .map(|(id, a)| {
            let (s, o) = a.wait_exit(T);
            assert!(s.success(), "agent {id} did not fly to the end:\n{o}");
            o
        })
        .collect();
    let run_dir = dir.join("run");
    let held = event_ticks(&run_dir, 3, "command_missing");
    let left = event_ticks(&run_dir, 3, "agent_left");
    let s = summary(&run_dir);
    let ticks = s["ticks"].as_u64().unwrap();
    let dt = 0.01;
    // The cut is the longest run of consecutive held ticks (a loaded machine misses a few others).
    let (first, last) = held
        .chunk_by(|a, b| b == &(a + 1))
        .map(|run| (run[0], run[run.len() - 1]))
        .max_by_key(|(a, b)| b - a)
        .expect("the cut is recorded as held commands");
    let gap = (last - first + 1) as f64 * dt;
    let after = held.iter().filter(|&&k| k > last).count() as u64;
    eprintln!(
        "RESULT {link}: link of agent 3 cut for {:.2} s; held commands over ticks {first}..={last} ({gap:.2} s), {after} more held in the {} ticks after; agent_left {}; the same process flew on",
        cut_for.as_secs_f64(),
        ticks - last - 1,
        left.len()
    );
    // What the others made of vehicle 3 while it was cut off (sim time of the
    // held gap, plus the 0.5 s `stale_after` it takes to forget it).
    let (from, to) = (first as f64 * dt, last as f64 * dt + 0.6);
    let views: BTreeMap<usize, Roster> = (0..8)
        .filter(|&id| id != 3)
        .map(|id| {
            let (forgot, again) = roster_of(&logs[id], 3);
            let inside = |t: &f64| (from..=to).contains(t);
            let view =
                (forgot.into_iter().filter(|(t, _)| inside(t)).collect(), again.into_iter().filter(inside).collect());
            (id, view)
        })
        .collect();
    let forgot: Vec<(f64, f64)> = views.values().flat_map(|(f, _)| f.iter().copied()).collect();
    eprintln!(
        "RESULT {link}: over sim time {from:.2}..{to:.2} s, {} of 7 neighbours forgot vehicle 3 ((t, silent) = {forgot:?} s) and {} heard it again",
        views.values().filter(|(f, _)| !f.is_empty()).count(),
        views.values().filter(|(f, a)| !f.is_empty() && a.last() > f.last().map(|x| &x.0)).count(),
    );
    if link == "direct" {
        for (&id, (forgot, again)) in &views {
            let log = &logs[id];
            // Forgotten once or more (the agent's backlog of old truths after the
            // cut may flicker it once more), and in the end heard again.
            assert!(!forgot.is_empty(), "a neighbour forgets the cut-off vehicle:\n{log}");
            assert!(again.last() > forgot.last().map(|f| &f.0), "and hears it again when the link is back:\n{log}");
        }
        // Forgotten on the first picture after `stale_after`: one comes every tick.
        assert!(
            forgot.iter().all(|&(_, s)| (0.5..0.6).contains(&s)),
            "forgotten after stale_after = 0.5 s: {forgot:?}"
        );
    } else {
        // Relay: the world stands in with the truth, so a neighbour that kept
        // vehicle 3 within R_d (3 m) all along never loses it; the others may,
        // by the range cut, as they would without any cut.
        let near = near_all_along(&run_dir, 3, first, (to / dt) as u64, 3.0);
        eprintln!("RESULT relay: vehicles within R_d of vehicle 3 all through the cut: {near:?}");
        assert!(!near.is_empty(), "the test needs a neighbour that stays close");
        for &j in &near {
            let forgot = &views[&(j as usize)].0;
            assert!(forgot.is_empty(), "relay: vehicle {j} kept vehicle 3 in range, yet forgot it: {forgot:?}");
        }
    }
    assert!(left.is_empty(), "a 1 s cut must not end the agent's session (lease 4 s): left at {left:?}");
    assert!((0.5..3.5).contains(&gap), "the held gap ({gap:.2} s) should match the 1 s cut");
    assert!(last + 100 < ticks, "agent 3 answered again well before the end ({last} of {ticks})");
    assert!(after * 10 < ticks - last, "agent 3 answers again after the cut: {after} held of {}", ticks - last);
}

#[test]
fn a_1_s_partition_of_one_agent_is_survived_relay() {
    partition(6, "relay");
}

#[test]
fn a_1_s_partition_of_one_agent_is_survived_direct() {
    partition(7, "direct");
}

#[test]
fn a_cut_longer_than_the_lease_ends_the_agent_with_one_line_and_its_vehicle_flies_on() {
    let test = "a_cut_longer_than_the_lease_ends_the_agent_with_one_line_and_its_vehicle_flies_on";
    let Some(h) = hosts_or_skip(test, 8) else { return };
    let lone = h.add_spoke(8).unwrap_or_else(|e| panic!("creating the third namespace: {e}"));
    let dir = tmp("netns-long-cut");
    let (mut w, mut agents) =
        serve_with_a_lone_agent(&h, &lone, &dir.join("run"), "longcut", &["sim.duration=8.0".into()], "2");
    w.wait_line("tick 100", T);
    ip(&["-n", &h.world, "link", "set", &lone.world_if, "down"]).unwrap();
    let cut = std::time::Instant::now();
    let (status, out) = agents[3].wait_exit(Duration::from_secs(10));
    let ended = cut.elapsed();
    ip(&["-n", &h.world, "link", "set", &lone.world_if, "up"]).unwrap();
    eprintln!(
        "RESULT a cut beyond the 2 s lease: agent 3 ended {:.2} s after the cut: {}",
        ended.as_secs_f64(),
        out.trim().lines().last().unwrap_or("")
    );
    assert!(!status.success(), "the cut-off agent exits non-zero:\n{out}");
    assert!(out.contains("left before the end of the run"), "{out}");
    assert!(ended < Duration::from_secs(4), "the cut-off agent took {ended:?} to give up (lease 2 s)");
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "the world flies on without it:\n{out}");
    let run_dir = dir.join("run");
    let left = event_ticks(&run_dir, 3, "agent_left");
    assert_eq!(left.len(), 1, "the world records the loss");
    let s = summary(&run_dir);
    assert_eq!(s["completed"], true, "{s}");
    // Its vehicle flies on the last command it had: from the first tick the
    // command went missing to its last row (arrival or the end), one (v, ω),
    // and it moves.
    let held = event_ticks(&run_dir, 3, "command_missing");
    // The cut: the last run of consecutive held ticks before the loss (a
    // loaded machine may miss a few others earlier).
    let first = held
        .chunk_by(|a, b| b == &(a + 1))
        .rfind(|run| run[0] < left[0])
        .map(|run| run[0])
        .expect("the cut shows as held commands before the loss");
    let rows: Vec<(u64, [f64; 4])> = read(&run_dir, "trajectory.csv")
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[2] == "3")
        .map(|f| (f[0].parse().unwrap(), [3, 4, 6, 7].map(|i| f[i].parse::<f64>().unwrap())))
        .filter(|(k, _)| *k >= first)
        .collect();
    let (last_tick, last) = *rows.last().unwrap();
    let [x0, y0, v, omega] = rows[0].1;
    eprintln!(
        "RESULT after the loss: vehicle 3 flew ticks {first}..={last_tick} on (v, ω) = ({v}, {omega}), {:.2} m",
        (last[0] - x0).hypot(last[1] - y0)
    );
    assert!(last_tick > left[0], "vehicle 3 flies on after its agent left at tick {}", left[0]);
    for (k, r) in &rows[1..] {
        assert_eq!([r[2], r[3]], [v, omega], "tick {k}: vehicle 3 does not fly its last command");
    }
    assert!((last[0] - x0).hypot(last[1] - y0) > 1.0, "vehicle 3 stood still on its held command");
}
