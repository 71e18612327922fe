//! `uavca-world run` / `serve` with agent processes over Zenoh, against the
//! in-process reference. Loopback only, free ports, multicast scouting off
//! (the agents' and world's configs), every process reaped by its guard.

use std::process::Command;
use std::time::Duration;
use uavca_tests::*;

const T: Duration = Duration::from_secs(60);

fn world() -> Command {
    Command::new(bin("uavca-world"))
}

/// `uavca-world serve` of `scenario` for `run` on `endpoint`, writing into `out`.
fn serve(scenario: &std::path::Path, endpoint: &str, run: &str, extra: &[&str], out: &std::path::Path) -> Proc {
    Proc::start(
        world()
            .arg("serve")
            .arg(scenario)
            .args(["--listen", endpoint, "--run", run, "--join-timeout", "60"])
            .args(extra)
            .arg("--out")
            .arg(out),
    )
}

/// `uavca-world run` of circle-8 on the realtime clock for `duration` s: a run that stays live.
fn realtime_circle8(run: &str, duration: f64, out: &std::path::Path) -> Proc {
    circle8(run, duration, out, &["sim.clock=\"realtime\""])
}

fn circle8(run: &str, duration: f64, out: &std::path::Path, sets: &[&str]) -> Proc {
    let mut cmd = world();
    cmd.arg("run").arg(repo("scenarios/circle-8.toml"));
    for s in sets {
        cmd.args(["--set", s]);
    }
    cmd.args(["--set", &format!("sim.duration={duration:?}"), "--run", run, "--out"]).arg(out);
    Proc::start(&mut cmd)
}

fn agent(id: u32, endpoint: &str, run: &str) -> Proc {
    Proc::start(Command::new(bin("uavca-agent")).args([
        "--id",
        &id.to_string(),
        "--connect",
        endpoint,
        "--run",
        run,
        "--wait",
        "30",
    ]))
}

/// Flies `scenario` with `engine` (`sim` or `run`) and returns the run folder.
fn fly(engine: &str, scenario: &str, sets: &[&str], out: &std::path::Path) -> String {
    let mut cmd = world();
    cmd.arg(engine).arg(repo(scenario)).arg("--out").arg(out).arg("--force");
    for s in sets {
        cmd.args(["--set", s]);
    }
    let (status, output) = Proc::start(&mut cmd).wait_exit(T);
    assert!(status.success(), "{engine} {scenario} {sets:?} failed:\n{output}");
    read(out, "trajectory.csv")
}

#[test]
fn run_equals_sim_bit_for_bit() {
    let dir = tmp("equal");
    for scenario in ["scenarios/paper-5.1.toml", "scenarios/paper-5.2.toml", "scenarios/circle-8.toml"] {
        for sets in [vec![], vec!["link.delay=0.03"], vec!["link.loss=0.2"]] {
            let sim = fly("sim", scenario, &sets, &dir.join("sim"));
            let run = fly("run", scenario, &sets, &dir.join("run"));
            assert!(sim == run, "{scenario} {sets:?}: run differs from sim");
            assert!(sim.lines().count() > 200);
        }
    }
    // And run twice gives the same output.
    let a = fly("run", "scenarios/paper-5.2.toml", &["link.loss=0.2", "link.jitter=0.02"], &dir.join("a"));
    let b = fly("run", "scenarios/paper-5.2.toml", &["link.loss=0.2", "link.jitter=0.02"], &dir.join("b"));
    assert!(a == b);
    let s = summary(&dir.join("a"));
    assert_eq!(s["engine"], "run");
    assert!(s["link"]["dropped"].as_u64().unwrap() > 0);
}

#[test]
fn delay_costs_separation() {
    // With 50 ms of delay (5 ticks) each agent sees its neighbours where they
    // were 0.25 m ago: it enters danger later and latches (23) from stale
    // geometry, so the paper's scenario, which keeps 1.20 m without delay,
    // loses separation. This is Remark 1's no-delay assumption failing.
    let dir = tmp("delay");
    fly("run", "scenarios/paper-5.2.toml", &[], &dir.join("d0"));
    fly("run", "scenarios/paper-5.2.toml", &["link.delay=0.05"], &dir.join("d5"));
    let d0 = summary(&dir.join("d0"))["min_vehicle_separation"].as_f64().unwrap();
    let d5 = summary(&dir.join("d5"))["min_vehicle_separation"].as_f64().unwrap();
    assert!(d0 >= 1.0, "{d0}");
    assert!(d5 < d0 - 0.2 && d5 < 1.0, "delay 0.05 s: {d5} vs {d0}");
}

#[test]
fn one_process_per_vehicle() {
    let dir = tmp("procs");
    let run = format!("procs{}", std::process::id());
    let mut w = realtime_circle8(&run, 3.0, &dir);
    w.wait_line("roster complete", T);
    let needles = ["uavca-agent", "--run", run.as_str()];
    assert_eq!(count_processes(&needles), 8, "one agent process per vehicle while the run is live");
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    assert!(eventually(Duration::from_secs(10), || count_processes(&needles) == 0), "agents left behind");
}

#[test]
fn agents_may_start_before_the_world() {
    let dir = tmp("early");
    let ep = free_endpoint();
    let run = "early";
    let mut agents: Vec<Proc> = (0..3).map(|id| agent(id, &ep, run)).collect();
    let mut w = serve(&repo("scenarios/paper-5.2.toml"), &ep, run, &[], &dir);
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    for a in &mut agents {
        let (s, o) = a.wait_exit(T);
        assert!(s.success(), "{o}");
    }
    let sim_dir = tmp("early-sim");
    assert!(fly("sim", "scenarios/paper-5.2.toml", &[], &sim_dir) == read(&dir, "trajectory.csv"));
}

#[test]
fn an_agent_with_an_id_outside_the_run_is_told_the_ids_there_are() {
    // Each agent is sent the manifest of its own vehicle; an id the run does
    // not have gets the whole run, so the agent can name the ids it has.
    let dir = tmp("wrong-id");
    let ep = free_endpoint();
    let run = "wrongid";
    let mut w = serve(&repo("scenarios/paper-5.2.toml"), &ep, run, &[], &dir);
    w.wait_line("serving run", T);
    let (status, out) = agent(7, &ep, run).wait_exit(T);
    assert!(!status.success(), "{out}");
    assert!(out.contains("vehicle id 7 is not in scenario") && out.contains("[0, 1, 2]"), "{out}");
    let _agents: Vec<Proc> = (0..3).map(|id| agent(id, &ep, run)).collect();
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
}

#[test]
fn a_second_claim_is_refused_and_the_run_is_not_disturbed() {
    let dir = tmp("dup");
    let ep = free_endpoint();
    let run = "dup";
    let mut w = serve(&repo("scenarios/paper-5.2.toml"), &ep, run, &[], &dir);
    w.wait_line("serving run", T);
    let _a0 = agent(0, &ep, run);
    w.wait_line("admitted vehicle 0", T);
    let mut dup = agent(0, &ep, run);
    let (status, out) = dup.wait_exit(T);
    assert!(!status.success());
    assert!(out.contains("already flown by a live agent"), "{out}");
    let _a1 = agent(1, &ep, run);
    let _a2 = agent(2, &ep, run);
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    let events = read(&dir, "events.csv");
    assert!(events.contains("agent_refused"), "{events}");
    let sim_dir = tmp("dup-sim");
    assert!(
        fly("sim", "scenarios/paper-5.2.toml", &[], &sim_dir) == read(&dir, "trajectory.csv"),
        "the refused claim changed the run"
    );
}

#[test]
fn a_killed_agent_is_recorded_and_a_restart_takes_over() {
    let dir = tmp("kill");
    let ep = free_endpoint();
    let run = "kill";
    let mut w = serve(&repo("scenarios/paper-5.2.toml"), &ep, run, &["--set", "sim.clock=\"realtime\""], &dir);
    w.wait_line("serving run", T);
    let _a0 = agent(0, &ep, run);
    let mut a1 = agent(1, &ep, run);
    let _a2 = agent(2, &ep, run);
    w.wait_line("tick 50", T);
    a1.kill();
    w.wait_line("agent of vehicle 1 left", T);
    // Let the world fly on without it for a while before the restart.
    w.wait_line("tick 100", T);
    let _again = agent(1, &ep, run);
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    let events = read(&dir, "events.csv");
    let joins = events.lines().filter(|l| l.contains(",1,agent_joined,")).count();
    assert_eq!(joins, 2, "{events}");
    let left: Vec<&str> = events.lines().filter(|l| l.contains(",1,agent_left,")).collect();
    assert_eq!(left.len(), 1, "{events}");
    let left_tick: u64 = left[0].split(',').next().unwrap().parse().unwrap();
    let rejoin_tick: u64 = events
        .lines()
        .filter(|l| l.contains(",1,agent_joined,"))
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(rejoin_tick >= left_tick + 40, "left {left_tick} rejoined {rejoin_tick}");
    // While no agent flies it, vehicle 1 holds its last command.
    let omegas: Vec<String> = read(&dir, "trajectory.csv")
        .lines()
        .skip(1)
        .filter(|l| {
            let f: Vec<&str> = l.split(',').collect();
            f[2] == "1" && (left_tick + 1..rejoin_tick).contains(&f[0].parse::<u64>().unwrap())
        })
        .map(|l| l.split(',').nth(7).unwrap().to_string())
        .collect();
    assert!(omegas.len() >= 2 && omegas.windows(2).all(|w| w[0] == w[1]), "{omegas:?}");
    let s = summary(&dir);
    assert_eq!(s["arrived"], 3, "the run completes with the restarted agent");
}

#[test]
fn realtime_holds_its_rate_and_delivers_at_the_injected_delay() {
    let dir = tmp("rt");
    let file = dir.join("circle5.toml");
    let o = output_within(
        world()
            .args(["gen", "circle", "-n", "5", "--radius", "30", "--dt", "0.02", "--duration", "10", "--out"])
            .arg(&file),
        T,
    );
    assert!(o.status.success());
    let mut w = Proc::start(
        world()
            .arg("run")
            .arg(&file)
            .args(["--set", "sim.clock=\"realtime\"", "--set", "link.delay=0.1", "--out"])
            .arg(dir.join("run")),
    );
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    let s = summary(&dir.join("run"));
    let (sim_time, wall) = (s["sim_time"].as_f64().unwrap(), s["wall_seconds"].as_f64().unwrap());
    assert!((sim_time - 10.0).abs() < 1e-9, "{sim_time}");
    assert!(((wall - sim_time) / sim_time).abs() < 0.05, "tick rate off: {sim_time} s of ticks took {wall} s");
    let p50 = s["link"]["age"]["p50"].as_f64().unwrap();
    let p90 = s["link"]["age"]["p90"].as_f64().unwrap();
    assert!((0.095..0.14).contains(&p50) && p90 < 0.16, "delivered age p50 {p50} p90 {p90}");
    // A loaded 2-core machine misses a few 20 ms ticks: allow 5 % of the commands (5 vehicles per tick).
    let commands = s["ticks"].as_u64().unwrap() * 5;
    assert!(s["commands"]["missing"].as_u64().unwrap() * 20 < commands, "{}", s["commands"]);
}

#[test]
fn run_joins_a_router_it_does_not_own() {
    let dir = tmp("ext");
    let ep = free_endpoint();
    let mut router = Proc::start(world().args(["router", "--listen", &ep, "--for", "120"]));
    router.wait_line("zenoh router listening", T);
    let mut w = Proc::start(
        world()
            .arg("run")
            .arg(repo("scenarios/paper-5.2.toml"))
            .args(["--connect", &ep, "--set", "link.delay=0.03", "--out"])
            .arg(&dir),
    );
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    let sim_dir = tmp("ext-sim");
    assert!(fly("sim", "scenarios/paper-5.2.toml", &["link.delay=0.03"], &sim_dir) == read(&dir, "trajectory.csv"));
}

#[test]
fn an_arrived_vehicles_agent_waits_quietly_for_the_end() {
    // Vehicle 0 arrives after ~0.4 s; vehicle 1 flies ~2 s more. Agent 0 hears
    // nothing meanwhile: with --idle 0.3 it must check the world is alive and
    // keep waiting, then exit cleanly at the end.
    let dir = tmp("idle");
    let file = dir.join("short.toml");
    std::fs::write(
        &file,
        "name = \"short\"\n[sim]\ndt = 0.01\nduration = 4.0\nclock = \"realtime\"\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [2.0, 0.0]\n[[vehicles]]\nid = 1\nstart = [0.0, 5.0]\ngoal = [12.0, 5.0]\n",
    )
    .unwrap();
    let ep = free_endpoint();
    let mut w = serve(&file, &ep, "idle", &[], &dir.join("run"));
    w.wait_line("serving run", T);
    let mut a0 = Proc::start(Command::new(bin("uavca-agent")).args([
        "--id",
        "0",
        "--connect",
        &ep,
        "--run",
        "idle",
        "--idle",
        "0.3",
    ]));
    let mut a1 = agent(1, &ep, "idle");
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    for a in [&mut a0, &mut a1] {
        let (s, o) = a.wait_exit(T);
        assert!(s.success(), "{o}");
    }
    let s = summary(&dir.join("run"));
    assert_eq!(s["arrived"], 2);
    assert!(s["vehicles"][0]["time_to_goal"].as_f64().unwrap() < 1.0 && s["sim_time"].as_f64().unwrap() > 2.0, "{s}");
}

#[test]
fn ctrl_c_stops_the_run_and_leaves_no_agent_behind() {
    let dir = tmp("sigint");
    let run = format!("sigint{}", std::process::id());
    let mut w = realtime_circle8(&run, 30.0, &dir);
    w.wait_line("tick 50", T);
    let needles = ["uavca-agent", "--run", run.as_str()];
    assert_eq!(count_processes(&needles), 8);
    let sent = Command::new("kill").args(["-INT", &w.pid().to_string()]).status().unwrap();
    assert!(sent.success());
    let (status, out) = w.wait_exit(Duration::from_secs(20));
    assert!(!status.success(), "an interrupted run exits non-zero:\n{out}");
    assert!(out.contains("interrupted"), "{out}");
    assert!(eventually(Duration::from_secs(10), || count_processes(&needles) == 0), "agents left behind after Ctrl-C");
}

#[test]
fn a_killed_world_leaves_no_agent_behind_within_a_second_under_every_clock() {
    let configs: [(&str, &[&str]); 3] = [
        ("realtime", &["sim.clock=\"realtime\""]),
        ("realtime-5ms", &["sim.clock=\"realtime\"", "sim.dt=0.005"]),
        ("lockstep", &[]),
    ];
    for (name, sets) in configs {
        let dir = tmp(&format!("sigkill-{name}"));
        let run = format!("sigkill{name}{}", std::process::id()).replace('-', "");
        let mut w = circle8(&run, 30.0, &dir, sets);
        w.wait_line("tick 50", T);
        let needles = ["uavca-agent", "--run", run.as_str()];
        assert_eq!(count_processes(&needles), 8, "{name}");
        // SIGKILL: no handler runs, no goodbye is sent; only the parent-death signal is left.
        let killed = std::time::Instant::now();
        w.kill();
        let all_gone = eventually(Duration::from_secs(10), || count_processes(&needles) == 0);
        assert!(all_gone, "{name}: agents outlived their world");
        let gone = killed.elapsed();
        eprintln!("RESULT {name}: agents gone {:.0} ms after SIGKILL of their world", gone.as_secs_f64() * 1e3);
        assert!(gone < Duration::from_secs(1), "{name}: agents took {gone:?} to leave");
    }
}

#[test]
fn a_killed_agent_in_lockstep_is_noticed_at_once_a_restart_takes_over_and_the_run_completes() {
    let dir = tmp("killed-agent");
    let file = dir.join("circle.toml");
    let o = output_within(world().args(["gen", "circle", "-n", "8", "--radius", "40", "--out"]).arg(&file), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ep = free_endpoint();
    let run = "killed";
    let mut w = serve(&file, &ep, run, &[], &dir.join("run"));
    w.wait_line("serving run", T);
    let mut agents: Vec<Proc> = (0..8).map(|id| agent(id, &ep, run)).collect();
    w.wait_line("tick 300", T);
    let killed = std::time::Instant::now();
    agents[3].kill();
    w.wait_line("agent of vehicle 3 left", T);
    let noticed = killed.elapsed();
    // A new agent for the same id takes the vehicle over, mid-run.
    agents.push(agent(3, &ep, run));
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    let s = summary(&dir.join("run"));
    eprintln!(
        "RESULT killed agent noticed after {:.0} ms; commands missing {}; run of {} ticks completed",
        noticed.as_secs_f64() * 1e3,
        s["commands"]["missing"],
        s["ticks"]
    );
    assert!(noticed < Duration::from_secs(2), "the world took {noticed:?} to notice");
    // The world stopped waiting for it at once: at most the phase in flight went without its answer.
    assert!(s["commands"]["missing"].as_u64().unwrap() <= 2, "{}", s["commands"]);
    // Up to the first fault the flight is the clean reference's, row for row.
    let events = read(&dir.join("run"), "events.csv");
    let first_fault: u64 = events
        .lines()
        .filter(|l| l.contains(",agent_left,") || l.contains(",command_missing,"))
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .min()
        .expect("the kill is recorded");
    let sim_dir = dir.join("sim");
    let o = output_within(world().arg("sim").arg(&file).arg("--out").arg(&sim_dir), T);
    assert!(o.status.success());
    let prefix = |text: String| -> Vec<String> {
        text.lines()
            .skip(1)
            .filter(|l| l.split(',').next().unwrap().parse::<u64>().unwrap() < first_fault)
            .map(String::from)
            .collect()
    };
    let (flown, reference) =
        (prefix(read(&dir.join("run"), "trajectory.csv")), prefix(read(&sim_dir, "trajectory.csv")));
    assert!(flown.len() > 8 * 200, "the kill came after tick 300: {} rows before it", flown.len());
    assert!(flown == reference, "the flight before the kill differs from the reference");
    // The restart was admitted, and from then on vehicle 3 was flown by it: it answered its ticks.
    let joined: Vec<u64> = events
        .lines()
        .filter(|l| l.contains(",3,agent_joined,"))
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(joined.len(), 2, "the restarted agent was admitted: {joined:?}");
    let missing_after: usize = events
        .lines()
        .filter(|l| l.contains(",3,command_missing,"))
        .filter(|l| l.split(',').next().unwrap().parse::<u64>().unwrap() > joined[1])
        .count();
    assert_eq!(missing_after, 0, "the restarted agent answers every tick");
    let restarted = agents.last_mut().unwrap();
    let (status, out) = restarted.wait_exit(T);
    assert!(status.success(), "the restarted agent flew to the end of the run:\n{out}");
    for a in &mut agents {
        a.kill();
    }
}
